// The style and fracture folders of the panel (Clump, Frizz, Strays, Fracture), built from the binding table in
// styleBindings.ts through the panel's extension slot (Panel.registerSection).
//
// Controls are bound to small proxy objects whose getters read state.params at the moment, so a link, a reset or
// automation never leaves a stale slider (the host refreshes on every change), and whose setters replace the whole
// nested object through the actions' setParams(…, live = true): every style key regrooms while dragging (coalesced
// by the controller) and commits on release (onFinishChange). Ramps reuse the density ramp's editor.
import type GUI from 'lil-gui';
import { fromParams, type Ramp } from './rampModel';
import { RampWidget } from './rampWidget';
import type { GroomParamsPatch } from '../../core/session';
import type { AppState, DisplaySettings } from '../state/state';
import {
  bindingPath, FRACTURE_DISPLAY, nextPatternSeed, patchFor, readBinding, STYLE_SECTIONS, TUBE_CELLS_RANGE,
  tubeCellsFor, tubeCellsPatch, type RampAxis, type RampBinding, type StyleBinding,
} from './styleBindings';

/** The part of a lil-gui controller used here (tests pass a fake). */
export interface ControllerLike {
  name(name: string): this;
  onChange(callback: (value: never) => void): this;
  onFinishChange(callback: (value: never) => void): this;
  enable(enabled?: boolean): this;
  updateDisplay(): this;
}

/** The part of a lil-gui folder used here. */
export interface FolderLike {
  add<T extends object>(object: T, property: keyof T & string, min?: number | object | unknown[], max?: number, step?: number): ControllerLike;
  readonly $children: HTMLElement;
  close(): unknown;
}

/** Where the controls' edits go: the app's actions (an AppState in tests: the same two methods). */
export interface StyleActions {
  /** May reject (a refused patch: nothing changed, and the action said why). */
  setParams(patch: GroomParamsPatch, live?: boolean): unknown;
  setDisplay(patch: Partial<DisplaySettings>): void;
}

/** The panel's extension seam (Panel implements it; it calls the onRefresh listeners on every state change). */
export interface SectionHost {
  registerSection(title: string, build: (folder: FolderLike) => void): unknown;
  onRefresh(listener: () => void): void;
}

export interface RampHandle { set(ramp: Ramp): void }
export interface RampMountOptions {
  title: string;
  axis: RampAxis;
  initial: Ramp;
  onInput(ramp: Ramp): void;
  onCommit(ramp: Ramp): void;
}
export type RampMount = (folder: FolderLike, options: RampMountOptions) => RampHandle;

const T_AXIS = ['root (t=0)', 'along the strand', 'tip (t=1)'] as const;
const R_AXIS = ['axis (r=0)', 'radius', 'surface (r=1)'] as const;

/** Profiles over t: multipliers of a style effect from root to tip. */
const T_PRESETS: Record<string, Ramp> = {
  'constant': { keys: [{ x: 0, y: 1 }, { x: 1, y: 1 }], interp: 'linear' },
  'grow to tip': { keys: [{ x: 0, y: 0 }, { x: 1, y: 1 }], interp: 'smooth' },
  'tips only': { keys: [{ x: 0, y: 0 }, { x: 0.6, y: 0.1 }, { x: 1, y: 1 }], interp: 'smooth' },
  'mid-lengths': { keys: [{ x: 0, y: 0 }, { x: 0.5, y: 1 }, { x: 1, y: 0.2 }], interp: 'smooth' },
};
/** Stray selection over r. */
const R_PRESETS: Record<string, Ramp> = {
  'uniform': { keys: [{ x: 0, y: 1 }, { x: 1, y: 1 }], interp: 'linear' },
  'favour outside': { keys: [{ x: 0, y: 0.05 }, { x: 0.7, y: 0.3 }, { x: 1, y: 1 }], interp: 'linear' },
  'surface only': { keys: [{ x: 0, y: 0 }, { x: 0.8, y: 0 }, { x: 1, y: 1 }], interp: 'smooth' },
};

/** The real ramp: a RampWidget appended to the folder's children (as the density ramp in panel.ts). */
export const mountRampWidget: RampMount = (folder, options) => {
  const widget = new RampWidget(options.initial, {
    title: options.title,
    axis: options.axis === 't' ? T_AXIS : R_AXIS,
    xName: options.axis,
    yName: options.axis === 't' ? '×' : 'p',
    presets: options.axis === 't' ? T_PRESETS : R_PRESETS,
    onInput: options.onInput,
    onCommit: options.onCommit,
  });
  const host = document.createElement('div');
  host.className = 'lil-custom ramp-host';
  host.append(widget.dom);
  folder.$children.append(host);
  // Refreshes run on every change, the widget's own edits included: redraw only for a different ramp.
  return { set: (ramp) => { if (JSON.stringify(ramp) !== JSON.stringify(widget.value)) widget.set(ramp); } };
};

export interface StylePanel {
  /** Controllers by params path ('clump.count', …) and the fracture extras ('fracture.newPattern', 'fracture.tubeCells', 'fracture.clearTubeCells', 'display.subTubes', …). */
  readonly controllers: ReadonlyMap<string, ControllerLike>;
  readonly ramps: ReadonlyMap<string, RampHandle>;
  /** Pull state into the ramps and the per-tube control (the panel's refresh covers the rest). */
  refresh(): void;
}

export function installStylePanel(host: SectionHost, state: AppState, actions: StyleActions, mountRamp: RampMount = mountRampWidget): StylePanel {
  const controllers = new Map<string, ControllerLike>();
  const ramps = new Map<string, RampHandle>();
  const refreshers: Array<() => void> = [];
  const showState = (): void => {
    for (const c of controllers.values()) c.updateDisplay();
    for (const r of refreshers) r();
  };
  // A refused patch changed nothing: show the state again (the control still shows what was refused).
  const apply = (patch: GroomParamsPatch, live = false): void => {
    void Promise.resolve(actions.setParams(patch, live)).catch(showState);
  };

  const bindOne = (folder: FolderLike, proxy: Record<string, unknown>, b: StyleBinding): void => {
    const path = bindingPath(b);
    // Release: the group as it is now, committed (not live).
    const commit = (): void => apply({ [b.group]: state.params[b.group] }, false);
    if (b.kind === 'ramp') {
      ramps.set(path, mountRamp(folder, {
        title: b.title,
        axis: b.axis,
        initial: rampOf(state, b),
        onInput: (r) => apply(patchFor(state.params, b, r), true),
        onCommit: commit,
      }));
      refreshers.push(() => ramps.get(path)?.set(rampOf(state, b)));
      return;
    }
    Object.defineProperty(proxy, b.key, {
      enumerable: true,
      get: () => readBinding(state.params, b),
      set: (value: unknown) => apply(patchFor(state.params, b, value), true),
    });
    const c = b.kind === 'number'
      ? folder.add(proxy, b.key, b.min, b.max, b.step)
      : folder.add(proxy, b.key);
    controllers.set(path, c.name(b.label).onFinishChange(commit));
  };

  for (const section of STYLE_SECTIONS) {
    host.registerSection(section.title, (folder) => {
      const proxy: Record<string, unknown> = {};
      for (const b of section.bindings) bindOne(folder, proxy, b);
      if (section.group === 'fracture') addFractureExtras(folder);
      if (!section.open) folder.close();
    });
  }

  function addFractureExtras(folder: FolderLike): void {
    const buttons = {
      newPattern: (): void => {
        const f = state.params.fracture;
        apply({ fracture: { ...f, seed: nextPatternSeed(f.seed) } });
      },
      clearTubeCells: (): void => {
        if (state.selectedTube < 0) return;
        apply(tubeCellsPatch(state.params, state.selectedTube, null));
      },
    };
    controllers.set('fracture.newPattern', folder.add(buttons, 'newPattern').name('new pattern'));

    // K for the selected tube: an override in params.fracture.tubeCells (the tube card shows which applies).
    const perTube: Record<string, unknown> = {};
    Object.defineProperty(perTube, 'tubeCells', {
      enumerable: true,
      get: () => tubeCellsFor(state.params.fracture, state.selectedTube).cells,
      set: (value: unknown) => {
        if (state.selectedTube < 0) return;
        apply(tubeCellsPatch(state.params, state.selectedTube, Number(value)), true);
      },
    });
    const tubeCells = folder.add(perTube, 'tubeCells', TUBE_CELLS_RANGE.min, TUBE_CELLS_RANGE.max, TUBE_CELLS_RANGE.step)
      .onFinishChange(() => apply({ fracture: state.params.fracture }, false));
    const clear = folder.add(buttons, 'clearTubeCells').name('selected tube: use the groom’s cells');
    controllers.set('fracture.tubeCells', tubeCells);
    controllers.set('fracture.clearTubeCells', clear);

    // The user's own cell sites, as JSON in the unit disc ([] = seeded random sites). lil-gui writes the text on
    // every keystroke: it is kept as a draft and applied on Enter or blur, so half-typed JSON is never refused.
    let sitesDraft: string | null = null;
    const sites: Record<string, unknown> = {};
    Object.defineProperty(sites, 'sites', {
      enumerable: true,
      get: () => sitesDraft ?? JSON.stringify(state.params.fracture.sites),
      set: (text: unknown) => { sitesDraft = String(text); },
    });
    const sitesControl = folder.add(sites, 'sites').name('sites [[x, y], …]').onFinishChange(() => {
      const text = sitesDraft ?? '[]';
      sitesDraft = null;
      let value: unknown = text;  // not JSON: the schema check refuses it and says what a site list is
      try { value = JSON.parse(text); } catch { /* keep the text */ }
      apply({ fracture: { sites: value as Array<[number, number]> } });
    });
    controllers.set('fracture.sites', sitesControl);

    const display: Record<string, unknown> = {};
    for (const { key, label } of FRACTURE_DISPLAY) {
      Object.defineProperty(display, key, {
        enumerable: true,
        get: () => state.display[key],
        set: (value: unknown) => actions.setDisplay({ [key]: value }),
      });
      controllers.set(`display.${key}`, folder.add(display, key).name(label));
    }

    const updateTubeControls = (): void => {
      const tube = state.selectedTube;
      const { override } = tubeCellsFor(state.params.fracture, tube);
      const on = state.params.fracture.enabled;
      tubeCells.name(tube < 0 ? 'cells, selected tube (none)' : `cells, tube ${tube}${override ? ' (own)' : ''}`);
      tubeCells.enable(on && tube >= 0).updateDisplay();
      clear.enable(on && override);
      // The pattern's controls mean nothing while fracture is off (the toggle itself and the display stay live).
      for (const key of ['cells', 'seed', 'section', 'separation', 'taper', 'newPattern', 'sites']) controllers.get(`fracture.${key}`)?.enable(on);
    };
    state.selectionChanged.add(updateTubeControls);
    refreshers.push(updateTubeControls);
    updateTubeControls();
  }

  const panel: StylePanel = {
    controllers,
    ramps,
    refresh: () => { for (const r of refreshers) r(); },
  };
  host.onRefresh(panel.refresh);
  return panel;
}

function rampOf(state: AppState, b: RampBinding): Ramp {
  return fromParams(readBinding(state.params, b) as Parameters<typeof fromParams>[0]);
}

/** lil-gui's folder must satisfy FolderLike: a compile error here means the two drifted apart. */
type Assert<T extends true> = T;
export type GuiIsFolderLike = Assert<GUI extends FolderLike ? true : false>;
