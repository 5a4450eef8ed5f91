// The one state object of the app (STYLE.md, three.js editor): the groom parameters (sent to the core as-is),
// the display settings (viewer only, never regroom) and the selection, each with a change signal. Every change
// goes through a method here, which notifies: the panel, the groom loop and the autosave listen.
import { CORE_SCHEMA, coreDefaults } from '../../core/coreSchema';
import { applyParamsPatch, type GroomParams, type GroomParamsPatch } from '../../core/params';
import type { ColorSource, DisplayMode, DisplaySettings, MeshDisplay } from '../../viewer/displayTypes';
import { Signal } from './signals';

export type { ColorSource, DisplayMode, DisplaySettings, MeshDisplay };

/**
 * Where the app's defaults differ from the core's, on purpose (the one place that says so):
 * - hairsPerTube: the app opens at 1000 hairs per tube so slider drags stay interactive on a CPU (the core's and
 *   the CLI's default, the paper's 4000, is one drag away);
 * - clump, frizz, strays: the core's defaults are the bare method (no clumps, frizz or strays, so the CLI's output
 *   is the paper's); the app opens with a light groom look, chosen on the sample groom.
 * The same params in the CLI give the same strands (same checksum): "Export style" writes them for --style.
 */
export const APP_DEFAULTS: GroomParamsPatch = {
  hairsPerTube: 1000,
  clump: { count: 6, strength: 0.3 },
  frizz: { amplitude: 0.04, frequency: 5 },
  strays: { percent: 1, amount: 0.8, length: 0.15 },
};

/** The core's defaults (its parameter table) with APP_DEFAULTS over them. */
export function defaultParams(): GroomParams {
  const merged = applyParamsPatch(CORE_SCHEMA, coreDefaults(), APP_DEFAULTS);
  if (!merged.ok) throw new Error(`APP_DEFAULTS: ${merged.message}`);  // a programming error, caught by the tests
  return merged.params;
}

export function defaultDisplay(): DisplaySettings {
  return {
    mode: 'shaded',
    percent: 100,
    rootColor: '#3b2314',
    tipColor: '#d9a066',
    colorSource: 'gradient',
    width: 1,
    minPixels: 1,
    mesh: 'hidden',
    fieldColors: false,
    isolines: false,
    rings: false,
    medialAxes: false,
    rootTipMarkers: false,
    fracturePattern: true,
    subTubes: false,
  };
}

export interface ParamsChange {
  keys: Array<keyof GroomParams>;
  /** true while a slider is being dragged; the commit on release comes with false (the autosave waits for it). */
  live: boolean;
}

export type ParamsUpdate = { ok: true } | { ok: false; message: string };

export class AppState {
  /** Read freely; change only through the methods below, which notify (the panel refreshes on their signals). */
  readonly params: GroomParams = defaultParams();
  readonly display: DisplaySettings = defaultDisplay();
  /** The selected tube id, or -1. */
  selectedTube = -1;
  private restoringNow = false;
  /**
   * Asked about every accepted patch before it applies: a reason refuses it like an out-of-range value (the
   * groom controller's strand memory check, core/budget.ts). Not asked by restore(): a link or the autosave names
   * its mesh, which the controller has not loaded yet, and the core still checks that groom.
   */
  budgetCheck: ((params: GroomParams) => string | null) | null = null;

  readonly paramsChanged = new Signal<ParamsChange>();
  readonly displayChanged = new Signal<keyof DisplaySettings | null>();
  readonly selectionChanged = new Signal<number>();

  /**
   * Merge a patch into params as the core does (nested objects key by key: `{fracture: {cells: 4}}` changes one
   * key) and notify. The patch is checked against the core's schema first: a refused patch changes nothing and
   * returns the reason, naming the key.
   */
  setParams(patch: GroomParamsPatch, live = false): ParamsUpdate {
    const result = applyParamsPatch(CORE_SCHEMA, this.params, patch);
    if (!result.ok) return { ok: false, message: result.message };
    const refusal = this.restoringNow ? null : this.budgetCheck?.(result.params) ?? null;
    if (refusal !== null) return { ok: false, message: refusal };
    const keys = [...new Set(result.keys.map((k) => k.split('.')[0]))] as Array<keyof GroomParams>;
    for (const key of keys) (this.params as unknown as Record<string, unknown>)[key] = result.params[key];
    this.paramsChanged.dispatch({ keys, live });
    return { ok: true };
  }

  setDisplay(patch: Partial<DisplaySettings>): void {
    Object.assign(this.display, patch);
    const keys = Object.keys(patch) as Array<keyof DisplaySettings>;
    this.displayChanged.dispatch(keys.length === 1 ? keys[0] : null);
  }

  /**
   * Replace params and display with a link's or the autosave's, applied before their mesh opens, and notify both.
   * Listeners see `restoring`: views refresh, nothing regrooms or autosaves (the mesh about to open grooms with
   * these settings, and it is what the autosave must name).
   */
  restore(params: GroomParams, display: DisplaySettings): ParamsUpdate {
    this.restoringNow = true;
    try {
      const update = this.setParams(params);
      this.setDisplay(display);
      return update;
    } finally {
      this.restoringNow = false;
    }
  }

  /** true while restore() notifies. */
  get restoring(): boolean {
    return this.restoringNow;
  }

  select(tube: number): void {
    if (tube === this.selectedTube) return;
    this.selectedTube = tube;
    this.selectionChanged.dispatch(tube);
  }
}

