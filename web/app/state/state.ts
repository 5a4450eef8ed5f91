// The one state object of the app (STYLE.md, three.js editor): the groom parameters (sent to the core as-is),
// the display settings (viewer only, never regroom) and the selection, each with a change signal. Every change
// goes through a method here, which notifies: the panel, the groom loop and the autosave listen.
import type { GroomParams } from '../../core/session';
import type { ColorSource, DisplayMode, DisplaySettings, MeshDisplay } from '../../viewer/displayTypes';
import { Signal } from './signals';

export type { ColorSource, DisplayMode, DisplaySettings, MeshDisplay };

/**
 * The defaults of the core (wasm/src/params.cpp), except:
 * - hairsPerTube: the app opens at 1000 hairs per tube so slider drags stay interactive on a CPU (the core's and
 *   the CLI's default, METHOD's 4000, is one drag away);
 * - style: the core's defaults are the bare method (no clumps, frizz or strays, so the CLI's output is the
 *   paper's); the app opens with a light groom look, chosen on the sample groom.
 * The same params in the CLI give the same strands (same checksum): "Export style" writes them for --style.
 */
export function defaultParams(): GroomParams {
  return {
    lambda: 1.5,
    field: 'auto',
    nev: 5,
    isolines: 32,
    spacing: 'arclength',
    pointsPerRing: 24,
    denseValues: 64,
    maxTurnDegrees: 15,
    hairsPerTube: 1000,
    smoothing: { iterations: 0, strength: 0.5 },
    project: true,
    density: { keys: [[0, 1], [1, 1]], interp: 'linear' },
    jitter: 0.5,
    seed: 1,
    upsample: 1,
    rootWidth: 0.01,
    taper: { keys: [[0, 1], [1, 0.2]], interp: 'linear' },
    clump: { count: 6, strength: 0.3, profile: { keys: [[0, 0], [1, 1]], interp: 'smooth' } },
    frizz: { amplitude: 0.04, frequency: 5, profile: { keys: [[0, 0], [0.3, 0.6], [1, 1]], interp: 'smooth' } },
    strays: {
      percent: 1,
      distribution: { keys: [[0, 0.05], [0.7, 0.3], [1, 1]], interp: 'linear' },
      amount: 0.8,
      noise: 0.3,
      length: 0.15,
    },
    fracture: {
      enabled: false,
      cells: 5,
      tubeCells: [],
      seed: 1,
      sites: [],
      section: 0,
      separation: 0.3,
      taper: 0,
    },
    geodesic: false,
    flipAll: false,
    flip: [],
  };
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

/** Keys whose change re-runs the parameterization (field, isolines, rings): regroom on release, not while dragging. */
export const SLOW_KEYS: ReadonlyArray<keyof GroomParams> = ['isolines', 'spacing', 'lambda', 'field', 'pointsPerRing', 'nev', 'denseValues', 'maxTurnDegrees'];

export interface ParamsChange {
  keys: Array<keyof GroomParams>;
  /** true while a slider is being dragged (coalesce, the pool drops stale work). */
  live: boolean;
}

export class AppState {
  /** Read freely; change only through the methods below, which notify (the panel refreshes on their signals). */
  readonly params: GroomParams = defaultParams();
  readonly display: DisplaySettings = defaultDisplay();
  /** The selected tube id, or -1. */
  selectedTube = -1;
  private restoringNow = false;

  readonly paramsChanged = new Signal<ParamsChange>();
  readonly displayChanged = new Signal<keyof DisplaySettings | null>();
  readonly selectionChanged = new Signal<number>();

  /** Apply a patch to params (nested objects replaced whole, like the core) and notify. */
  setParams(patch: Partial<GroomParams>, live = false): void {
    this.paramsChanged.dispatch({ keys: this.assignParams(patch), live });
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
  restore(params: GroomParams, display: DisplaySettings): void {
    this.restoringNow = true;
    try {
      this.paramsChanged.dispatch({ keys: this.assignParams(params), live: false });
      this.setDisplay(display);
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

  private assignParams(patch: Partial<GroomParams>): Array<keyof GroomParams> {
    const keys = Object.keys(patch) as Array<keyof GroomParams>;
    for (const key of keys) {
      const value = patch[key];
      if (value === undefined) continue;
      (this.params as unknown as Record<string, unknown>)[key] = structuredCloneSafe(value);
    }
    return keys;
  }
}

function structuredCloneSafe<T>(value: T): T {
  return typeof value === 'object' && value !== null ? JSON.parse(JSON.stringify(value)) as T : value;
}
