// The control panel: lil-gui bound to the state's params and display objects (STYLE.md, three.js examples).
// Slow parameters (they re-run the parameterization: isolines, spacing, λ, field mode, points per ring) regroom on
// release (onFinishChange); fast ones (hairs, ramp, jitter, seed, smoothing, upsample) regroom while dragging
// (onChange, coalesced to one request per frame by the controller; the pool drops stale work). Display settings
// never regroom.
//
// Between "Distribution" and "Display" sits the extension slot: registerSection() adds a folder there (the style
// and fracture folders of stylePanel.ts); onRefresh() lets them pull state on refresh() too.
import GUI from 'lil-gui';
import type { GroomParams } from '../../core/session';
import { fromParams, toParams, type Ramp } from './rampModel';
import { RampWidget } from './rampWidget';
import type { AppState } from '../state/state';

export interface PanelActions {
  openFile(): void;
  openUrl(): void;
  exportObj(): void;
  exportJson(): void;
  exportUsd(): void;
  exportHair(): void;
  exportGuides(): void;
  exportSubTubes(): void;
  exportStyle(): void;
  copyLink(): void;
  resetParams(): void;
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
    const live = (keys: Array<keyof GroomParams>) => () => state.notifyParams(keys, true);
    const commit = (keys: Array<keyof GroomParams>) => () => state.notifyParams(keys, false);

    const file = this.gui.addFolder('File');
    file.add(actions, 'openFile').name('Open mesh… (or drop)');
    file.add(actions, 'openUrl').name('Open mesh from URL…');
    file.add(actions, 'copyLink').name('Copy link to this groom');
    const exports = file.addFolder('Export');
    exports.add(actions, 'exportUsd').name('Strands, USD (.usda)');
    exports.add(actions, 'exportHair').name('Strands, Cem Yuksel (.hair)');
    exports.add(actions, 'exportObj').name('Strands, OBJ polylines');
    exports.add(actions, 'exportJson').name('Strands, JSON');
    exports.add(actions, 'exportGuides').name('Guides (medial axes), OBJ');
    exports.add(actions, 'exportSubTubes').name('Fracture sub-tubes, OBJ');
    exports.add(actions, 'exportStyle').name('Style (for the CLI\'s --style)');
    file.add(actions, 'resetParams').name('Reset parameters');
    file.close();

    // --- Parameterization (slow) ---
    const param = this.gui.addFolder('Parameterization');
    const setIsolines = (): void => {
      p.isolines = this.ui.isolinesAuto ? 'auto' : Math.round(this.ui.isolineCount);
      count.enable(!this.ui.isolinesAuto);
      state.notifyParams(['isolines']);
    };
    param.add(this.ui, 'isolinesAuto').name('isolines: auto').onFinishChange(setIsolines);
    const count = param.add(this.ui, 'isolineCount', 4, 128, 1).name('isolines').onFinishChange(setIsolines);
    count.enable(!this.ui.isolinesAuto);
    param.add(p, 'spacing', ['arclength', 'isovalue']).name('spacing').onFinishChange(commit(['spacing']));
    param.add(p, 'lambda', 0, 10, 0.05).name('λ (polygon stiffness)').onFinishChange(commit(['lambda']));
    param.add(p, 'field', ['auto', 'harmonic', 'fiedler']).name('field').onFinishChange(commit(['field']));

    // --- Strands (fast unless noted) ---
    const strands = this.gui.addFolder('Strands');
    strands.add(p, 'hairsPerTube', 1, 20000, 1).name('hairs per tube').onChange(live(['hairsPerTube'])).onFinishChange(commit(['hairsPerTube']));
    strands.add(p, 'pointsPerRing', 4, 64, 1).name('points per ring').onFinishChange(commit(['pointsPerRing']));
    const setSmoothing = (isLive: boolean) => (): void => {
      p.smoothing = { iterations: Math.round(this.ui.smoothingIterations), strength: this.ui.smoothingStrength };
      state.notifyParams(['smoothing'], isLive);
    };
    strands.add(this.ui, 'smoothingIterations', 0, 20, 1).name('smoothing iterations').onChange(setSmoothing(true)).onFinishChange(setSmoothing(false));
    strands.add(this.ui, 'smoothingStrength', 0, 1, 0.01).name('smoothing strength').onChange(setSmoothing(true)).onFinishChange(setSmoothing(false));
    strands.add(p, 'project').name('project onto surface').onChange(commit(['project']));
    strands.add(p, 'seed', 0, 99999, 1).name('seed').onChange(live(['seed'])).onFinishChange(commit(['seed']));
    strands.add({ reseed: () => { p.seed = Math.floor(Math.random() * 100000); this.refresh(); state.notifyParams(['seed']); } }, 'reseed').name('new seed');
    strands.add(p, 'upsample', 1, 8, 1).name('upsample').onChange(live(['upsample'])).onFinishChange(commit(['upsample']));

    // --- Distribution ---
    const dist = this.gui.addFolder('Distribution');
    this.rampWidget = new RampWidget(fromParams(p.density), {
      title: 'density over radius (axis → surface)',
      onInput: (ramp: Ramp) => { p.density = toParams(ramp); state.notifyParams(['density'], true); },
      onCommit: (ramp: Ramp) => { p.density = toParams(ramp); state.notifyParams(['density'], false); },
    });
    const rampHost = document.createElement('div');
    rampHost.className = 'lil-custom ramp-host';
    rampHost.append(this.rampWidget.dom);
    dist.$children.append(rampHost);
    dist.add(p, 'jitter', 0, 1, 0.01).name('jitter').onChange(live(['jitter'])).onFinishChange(commit(['jitter']));

    // --- (extension slot: style, fracture) ---

    // --- Display (viewer only) ---
    const d = state.display;
    const disp = this.gui.addFolder('Display');
    this.displayFolder = disp;
    const show = (key: keyof typeof d) => () => state.notifyDisplay(key);
    disp.add(d, 'mode', { 'fast (lines)': 'fast', 'shaded (ribbons)': 'shaded' }).name('mode').onChange(show('mode'));
    disp.add(d, 'percent', 0, 100, 1).name('display %').onChange(show('percent'));
    disp.addColor(d, 'rootColor').name('root colour').onChange(show('rootColor'));
    disp.addColor(d, 'tipColor').name('tip colour').onChange(show('tipColor'));
    disp.add(d, 'colorSource', {
      'root → tip gradient': 'gradient',
      'mesh colours × gradient': 'mesh',
      'texture × gradient': 'texture',
      'by clump / cell': 'clump',
    }).name('colour').onChange(show('colorSource'));
    disp.add(d, 'width', 0.1, 10, 0.05).name('width ×').onChange(show('width'));
    disp.add(d, 'minPixels', 0.25, 4, 0.05).name('min width (px)').onChange(show('minPixels'));
    disp.add(d, 'mesh', ['hidden', 'wireframe', 'translucent']).name('mesh').onChange(show('mesh'));
    const debug = disp.addFolder('Debug layers');
    debug.add(d, 'fieldColors').name('field colour map').onChange(show('fieldColors'));
    debug.add(d, 'isolines').name('isolines').onChange(show('isolines'));
    debug.add(d, 'rings').name('rings').onChange(show('rings'));
    debug.add(d, 'medialAxes').name('medial axes').onChange(show('medialAxes'));
    debug.add(d, 'rootTipMarkers').name('root / tip markers').onChange(show('rootTipMarkers'));
    debug.close();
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

  /** Call `listener` at the end of every refresh() (extension folders with state of their own, e.g. ramps). */
  onRefresh(listener: () => void): void {
    this.refreshListeners.push(listener);
  }

  /** Pull the state into every control (after a link, reset or automation setParams). */
  refresh(): void {
    const p = this.state.params;
    this.ui.isolinesAuto = p.isolines === 'auto';
    if (typeof p.isolines === 'number') this.ui.isolineCount = p.isolines;
    this.ui.smoothingIterations = p.smoothing.iterations;
    this.ui.smoothingStrength = p.smoothing.strength;
    for (const c of this.gui.controllersRecursive()) {
      c.updateDisplay();
      if (c.property === 'isolineCount') c.enable(!this.ui.isolinesAuto);
    }
    this.rampWidget.set(fromParams(p.density));
    for (const listener of this.refreshListeners) listener();
  }
}
