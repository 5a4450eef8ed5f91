// The control panel: lil-gui over the state's params and display settings (STYLE.md, three.js examples).
// The params controls are the rows of paramControls.ts (label, slider span) over the core's schema (kind, options,
// range, stage): a key whose stage re-runs the parameterization (isolines, spacing, λ, field, points per ring, …)
// regrooms on release; the others regroom while dragging (coalesced to one request per frame by the controller;
// the pool drops stale work). Display settings never regroom.
//
// Controls are bound to views of the state that write through the actions (the same ones window.hairtubes uses),
// and the panel refreshes itself on every params or display change, whoever made it.
// Between "Distribution" and "Display" sits the extension slot: registerSection() adds a folder there (the style
// and fracture folders of stylePanel.ts); onRefresh() lets them pull state on every refresh too.
import GUI from 'lil-gui';
import type { GroomParamsPatch } from '../../core/session';
import type { ExportKind } from '../../io/exports';
import { getPath } from '../../core/params';
import { isSlowKey, PARAM_CONTROLS, specOf, type ParamControl, type ParamFolder } from './paramControls';
import { fromParams, toParams, type Ramp } from './rampModel';
import { mountRampWidget, type RampHandle } from './stylePanel';
import type { AppState, DisplaySettings } from '../state/state';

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

/** A params patch setting one key path ("smoothing.strength" → {smoothing: {strength}}): nested keys merge. */
function patchOf(key: string, value: unknown): GroomParamsPatch {
  const [head, tail] = key.split('.');
  return (tail === undefined ? { [head]: value } : { [head]: { [tail]: value } }) as GroomParamsPatch;
}

/** lil-gui binds one property per control: the key path with its dot replaced. */
const propOf = (key: string): string => key.replace('.', '_');

/**
 * The object lil-gui binds the params controls to: reads the state, writes through actions.setParams. A slow key's
 * dragged value waits here until release (commit), so nothing re-runs the parameterization mid-drag; a fast key
 * regrooms live while dragging and commits on release. Integer keys are rounded (a typed 2.6 is 3).
 */
function paramsView(state: AppState, set: (patch: GroomParamsPatch, live?: boolean) => void): { view: Record<string, unknown>; commit: (key: string) => () => void } {
  const draft = new Map<string, unknown>();
  const view: Record<string, unknown> = {};
  for (const control of PARAM_CONTROLS) {
    const spec = specOf(control);
    if (spec.type === 'ramp' || spec.type === 'integerOrAuto') continue;  // their own editors
    Object.defineProperty(view, propOf(control.key), {
      enumerable: true,
      get: () => (draft.has(control.key) ? draft.get(control.key) : getPath(state.params as unknown as Record<string, unknown>, control.key)),
      set: (raw: unknown) => {
        const value = spec.type === 'integer' ? Math.round(Number(raw)) : raw;
        if (isSlowKey(control.key)) draft.set(control.key, value);
        else set(patchOf(control.key, value), true);
      },
    });
  }
  const commit = (key: string) => (): void => {
    const value = view[propOf(key)];
    draft.delete(key);
    set(patchOf(key, value), false);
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
  private readonly ui: { isolinesAuto: boolean; isolineCount: number };
  private readonly ramps = new Map<'density' | 'taper', RampHandle>();
  private readonly displayFolder: GUI;
  private readonly extensions: GUI[] = [];
  private readonly refreshListeners: Array<() => void> = [];

  constructor(container: HTMLElement, private state: AppState, actions: PanelActions) {
    this.gui = new GUI({ container, title: 'hairtubes' });
    const p = state.params;
    this.ui = {
      isolinesAuto: p.isolines === 'auto',
      isolineCount: typeof p.isolines === 'number' ? p.isolines : 32,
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

    // --- Parameterization, Strands, Distribution: one control per row of PARAM_CONTROLS, its kind from the schema ---
    const folders: Record<ParamFolder, GUI> = {
      Parameterization: this.gui.addFolder('Parameterization'),
      Strands: this.gui.addFolder('Strands'),
      Distribution: this.gui.addFolder('Distribution'),
    };
    const advanced = new Map<ParamFolder, GUI>();
    const hostOf = (control: ParamControl): GUI => {
      if (!control.advanced) return folders[control.folder];
      let folder = advanced.get(control.folder);
      if (!folder) {
        folder = folders[control.folder].addFolder('advanced');
        folder.close();
        advanced.set(control.folder, folder);
      }
      return folder;
    };
    for (const control of PARAM_CONTROLS) {
      const spec = specOf(control);
      const host = hostOf(control);
      const prop = propOf(control.key);
      if (spec.type === 'integerOrAuto') {
        this.addIsolines(host, control, set);
      } else if (spec.type === 'ramp') {
        const key = control.key as 'density' | 'taper';
        this.ramps.set(key, mountRampWidget(host, {
          title: control.title ?? control.label,
          axis: control.axis ?? 't',
          initial: fromParams(state.params[key]),
          onInput: (ramp: Ramp) => set({ [key]: toParams(ramp) }, true),
          onCommit: (ramp: Ramp) => set({ [key]: toParams(ramp) }, false),
        }));
      } else if (spec.type === 'enum') {
        host.add(params, prop, spec.options ?? []).name(control.label).onFinishChange(commit(control.key));
      } else if (spec.type === 'boolean') {
        host.add(params, prop).name(control.label).onFinishChange(commit(control.key));
      } else {
        const [min, max, step] = control.span ?? [spec.min ?? 0, spec.max ?? 1, spec.type === 'integer' ? 1 : 0.01];
        host.add(params, prop, min, max, step).name(control.label).onFinishChange(commit(control.key));
      }
      if (control.key === 'seed') host.add({ reseed: () => set({ seed: Math.floor(Math.random() * 100000) }) }, 'reseed').name('new seed');
    }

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

  /** isolines: "auto" or a count (the schema's integerOrAuto), as a checkbox and a slider; slow, so on release. */
  private addIsolines(host: GUI, control: ParamControl, set: (patch: GroomParamsPatch) => void): void {
    const [min, max, step] = control.span ?? [3, 128, 1];
    const apply = (): void => {
      count.enable(!this.ui.isolinesAuto);
      set({ isolines: this.ui.isolinesAuto ? 'auto' : Math.round(this.ui.isolineCount) });
    };
    host.add(this.ui, 'isolinesAuto').name(`${control.label}: auto`).onFinishChange(apply);
    const count = host.add(this.ui, 'isolineCount', min, max, step).name(control.label).onFinishChange(apply);
    count.enable(!this.ui.isolinesAuto);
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
    for (const c of this.gui.controllersRecursive()) {
      c.updateDisplay();
      if (c.property === 'isolineCount') c.enable(!this.ui.isolinesAuto);
    }
    for (const [key, ramp] of this.ramps) ramp.set(fromParams(p[key]));  // redraws only a different ramp
    for (const listener of this.refreshListeners) listener();
  }
}
