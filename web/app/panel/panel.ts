// The control panel: lil-gui over the state's params and display settings (STYLE.md, three.js examples).
// Slow parameters (they re-run the parameterization: isolines, spacing, λ, field mode, points per ring) regroom on
// release (onFinishChange); fast ones (hairs, ramp, jitter, seed, smoothing, upsample) regroom while dragging
// (onChange, coalesced to one request per frame by the controller; the pool drops stale work). Display settings
// never regroom.
//
// Controls are bound to views of the state that write through the actions (the same ones window.hairtubes uses),
// and the panel refreshes itself on every params or display change, whoever made it.
// Between "Distribution" and "Display" sits the extension slot: registerSection() adds a folder there (the style
// and fracture folders of stylePanel.ts); onRefresh() lets them pull state on every refresh too.
import GUI from 'lil-gui';
import type { GroomParams, GroomParamsPatch } from '../../core/session';
import type { ExportKind } from '../../io/exports';
import { fromParams, toParams, type Ramp } from './rampModel';
import { RampWidget } from './rampWidget';
import { SLOW_KEYS, type AppState, type DisplaySettings } from '../state/state';

/** What the panel's controls do: the same actions window.hairtubes is built from (shell/actions.ts). */
export interface PanelActions {
  /** May reject (a refused patch: nothing changed, and the action said why). */
  setParams(patch: GroomParamsPatch, live?: boolean): unknown;
  setDisplay(patch: Partial<DisplaySettings>): void;
  pickFile(): void;
  promptUrl(): void;
  exportFile(kind: ExportKind): unknown;
  copyLink(): unknown;
  resetParams(): void;
}

type PanelParamKey = 'spacing' | 'lambda' | 'field' | 'hairsPerTube' | 'pointsPerRing' | 'project' | 'seed' | 'upsample' | 'jitter';
const PANEL_PARAM_KEYS: readonly PanelParamKey[] = ['spacing', 'lambda', 'field', 'hairsPerTube', 'pointsPerRing', 'project', 'seed', 'upsample', 'jitter'];

/**
 * The object lil-gui binds the params controls to: reads the state, writes through actions.setParams. A slow key's
 * dragged value waits here until release (commit), so nothing regrooms the parameterization mid-drag.
 */
function paramsView(state: AppState, set: (patch: GroomParamsPatch, live?: boolean) => void): { view: Pick<GroomParams, PanelParamKey>; commit: (key: PanelParamKey) => () => void } {
  const draft = new Map<PanelParamKey, unknown>();
  const view = {} as Pick<GroomParams, PanelParamKey>;
  for (const key of PANEL_PARAM_KEYS) {
    Object.defineProperty(view, key, {
      enumerable: true,
      get: () => (draft.has(key) ? draft.get(key) : state.params[key]),
      set: (value: unknown) => {
        if (SLOW_KEYS.includes(key)) draft.set(key, value);
        else set({ [key]: value }, true);
      },
    });
  }
  const commit = (key: PanelParamKey) => (): void => {
    const value = view[key];
    draft.delete(key);
    set({ [key]: value }, false);
  };
  return { view, commit };
}

/** The display controls' object: reads the state, every write is a setDisplay (display never regrooms). */
function displayView(state: AppState, actions: PanelActions): DisplaySettings {
  const view = {} as DisplaySettings;
  for (const key of Object.keys(state.display) as Array<keyof DisplaySettings>) {
    Object.defineProperty(view, key, {
      enumerable: true,
      get: () => state.display[key],
      set: (value: unknown) => actions.setDisplay({ [key]: value }),
    });
  }
  return view;
}

export class Panel {
  readonly gui: GUI;
  private readonly ui: { isolinesAuto: boolean; isolineCount: number; smoothingIterations: number; smoothingStrength: number };
  private readonly rampWidget: RampWidget;
  private readonly displayFolder: GUI;
  private readonly extensions: GUI[] = [];
  private readonly refreshListeners: Array<() => void> = [];

  constructor(container: HTMLElement, private state: AppState, actions: PanelActions) {
    this.gui = new GUI({ container, title: 'hairtubes' });
    const p = state.params;
    this.ui = {
      isolinesAuto: p.isolines === 'auto',
      isolineCount: typeof p.isolines === 'number' ? p.isolines : 32,
      smoothingIterations: p.smoothing.iterations,
      smoothingStrength: p.smoothing.strength,
    };
    // A refused patch changed nothing: show the state again (the control still shows what was refused).
    const set = (patch: GroomParamsPatch, live = false): void => {
      void Promise.resolve(actions.setParams(patch, live)).catch(() => this.refresh());
    };
    const { view: params, commit } = paramsView(state, set);

    const file = this.gui.addFolder('File');
    const buttons = {
      openFile: () => actions.pickFile(),
      openUrl: () => actions.promptUrl(),
      copyLink: () => { void actions.copyLink(); },
      resetParams: () => actions.resetParams(),
    };
    file.add(buttons, 'openFile').name('Open mesh… (or drop)');
    file.add(buttons, 'openUrl').name('Open mesh from URL…');
    file.add(buttons, 'copyLink').name('Copy link to this groom');
    const exports = file.addFolder('Export');
    const exportButton = (kind: ExportKind, label: string): void => {
      exports.add({ [kind]: () => { void actions.exportFile(kind); } }, kind).name(label);
    };
    exportButton('usda', 'Strands, USD (.usda)');
    exportButton('hair', 'Strands, Cem Yuksel (.hair)');
    exportButton('obj', 'Strands, OBJ polylines');
    exportButton('json', 'Strands, JSON');
    exportButton('guides', 'Guides (medial axes), OBJ');
    exportButton('subtubes', 'Fracture sub-tubes, OBJ');
    exportButton('style', 'Style (for the CLI\'s --style)');
    file.add(buttons, 'resetParams').name('Reset parameters');
    file.close();

    // --- Parameterization (slow) ---
    const param = this.gui.addFolder('Parameterization');
    const setIsolines = (): void => {
      count.enable(!this.ui.isolinesAuto);
      set({ isolines: this.ui.isolinesAuto ? 'auto' : Math.round(this.ui.isolineCount) });
    };
    param.add(this.ui, 'isolinesAuto').name('isolines: auto').onFinishChange(setIsolines);
    const count = param.add(this.ui, 'isolineCount', 4, 128, 1).name('isolines').onFinishChange(setIsolines);
    count.enable(!this.ui.isolinesAuto);
    param.add(params, 'spacing', ['arclength', 'isovalue']).name('spacing').onFinishChange(commit('spacing'));
    param.add(params, 'lambda', 0, 10, 0.05).name('λ (polygon stiffness)').onFinishChange(commit('lambda'));
    param.add(params, 'field', ['auto', 'harmonic', 'fiedler']).name('field').onFinishChange(commit('field'));

    // --- Strands (fast unless noted) ---
    const strands = this.gui.addFolder('Strands');
    strands.add(params, 'hairsPerTube', 1, 20000, 1).name('hairs per tube').onFinishChange(commit('hairsPerTube'));
    strands.add(params, 'pointsPerRing', 4, 64, 1).name('points per ring').onFinishChange(commit('pointsPerRing'));
    const setSmoothing = (isLive: boolean) => (): void => {
      set({ smoothing: { iterations: Math.round(this.ui.smoothingIterations), strength: this.ui.smoothingStrength } }, isLive);
    };
    strands.add(this.ui, 'smoothingIterations', 0, 20, 1).name('smoothing iterations').onChange(setSmoothing(true)).onFinishChange(setSmoothing(false));
    strands.add(this.ui, 'smoothingStrength', 0, 1, 0.01).name('smoothing strength').onChange(setSmoothing(true)).onFinishChange(setSmoothing(false));
    strands.add(params, 'project').name('project onto surface').onFinishChange(commit('project'));
    strands.add(params, 'seed', 0, 99999, 1).name('seed').onFinishChange(commit('seed'));
    strands.add({ reseed: () => set({ seed: Math.floor(Math.random() * 100000) }) }, 'reseed').name('new seed');
    strands.add(params, 'upsample', 1, 8, 1).name('upsample').onFinishChange(commit('upsample'));

    // --- Distribution ---
    const dist = this.gui.addFolder('Distribution');
    this.rampWidget = new RampWidget(fromParams(p.density), {
      title: 'density over radius (axis → surface)',
      onInput: (ramp: Ramp) => set({ density: toParams(ramp) }, true),
      onCommit: (ramp: Ramp) => set({ density: toParams(ramp) }, false),
    });
    const rampHost = document.createElement('div');
    rampHost.className = 'lil-custom ramp-host';
    rampHost.append(this.rampWidget.dom);
    dist.$children.append(rampHost);
    dist.add(params, 'jitter', 0, 1, 0.01).name('jitter').onFinishChange(commit('jitter'));

    // --- (extension slot: style, fracture) ---

    // --- Display (viewer only) ---
    const d = displayView(state, actions);
    const disp = this.gui.addFolder('Display');
    this.displayFolder = disp;
    disp.add(d, 'mode', { 'fast (lines)': 'fast', 'shaded (ribbons)': 'shaded' }).name('mode');
    disp.add(d, 'percent', 0, 100, 1).name('display %');
    disp.addColor(d, 'rootColor').name('root colour');
    disp.addColor(d, 'tipColor').name('tip colour');
    disp.add(d, 'colorSource', {
      'root → tip gradient': 'gradient',
      'mesh colours × gradient': 'mesh',
      'texture × gradient': 'texture',
      'by clump / cell': 'clump',
    }).name('colour');
    disp.add(d, 'width', 0.1, 10, 0.05).name('width ×');
    disp.add(d, 'minPixels', 0.25, 4, 0.05).name('min width (px)');
    disp.add(d, 'mesh', ['hidden', 'wireframe', 'translucent']).name('mesh');
    const debug = disp.addFolder('Debug layers');
    debug.add(d, 'fieldColors').name('field colour map');
    debug.add(d, 'isolines').name('isolines');
    debug.add(d, 'rings').name('rings');
    debug.add(d, 'medialAxes').name('medial axes');
    debug.add(d, 'rootTipMarkers').name('root / tip markers');
    debug.close();

    // Whoever changed the state (a link, reset, the education mode, automation, another control), every control
    // shows it.
    state.paramsChanged.add(() => this.refresh());
    state.displayChanged.add(() => this.refresh());
  }

  /**
   * Add a folder in the extension slot (after Distribution, before Display) and let `build` fill it. Safe to call
   * with no builder (an empty folder is not created) and any number of times; returns the folder or null.
   */
  registerSection(title: string, build?: (folder: GUI) => void): GUI | null {
    if (!build) return null;
    const folder = this.gui.addFolder(title);
    // lil-gui appends new folders at the end; move it just before Display (after earlier extensions).
    this.displayFolder.domElement.before(folder.domElement);
    this.extensions.push(folder);
    build(folder);
    return folder;
  }

  /** Call `listener` whenever the panel refreshes (extension folders with state of their own, e.g. ramps). */
  onRefresh(listener: () => void): void {
    this.refreshListeners.push(listener);
  }

  /** Pull the state into every control; runs on every params or display change. */
  private refresh(): void {
    const p = this.state.params;
    this.ui.isolinesAuto = p.isolines === 'auto';
    if (typeof p.isolines === 'number') this.ui.isolineCount = p.isolines;
    this.ui.smoothingIterations = p.smoothing.iterations;
    this.ui.smoothingStrength = p.smoothing.strength;
    for (const c of this.gui.controllersRecursive()) {
      c.updateDisplay();
      if (c.property === 'isolineCount') c.enable(!this.ui.isolinesAuto);
    }
    // Not while it is the widget's own edit coming back (a redraw per pointer move for nothing).
    const density = fromParams(p.density);
    if (JSON.stringify(density) !== JSON.stringify(this.rampWidget.value)) this.rampWidget.set(density);
    for (const listener of this.refreshListeners) listener();
  }
}
