// The style and fracture controls as data (METHOD §9–10): which params path each control edits, its label and its
// slider span. The range the core accepts comes from the core's parameter table (web/core/coreSchema.ts); a test
// keeps every span inside it. stylePanel.ts turns this table into lil-gui folders; the tests read it directly.
//
// Every one of these keys is fast: style runs while the buffers are assembled and fracture splits the rings, so
// none of them re-runs the eigen solve (their schema stage is style or fracture) and all regroom while dragging.
// Nested params objects are replaced whole (state.setParams({ clump: { ...clump, count } })), as the core does.
import { CORE_SCHEMA } from '../../core/coreSchema';
import { paramSpec } from '../../core/params';
import type { ClumpParams, FractureParams, FrizzParams, GroomParams, GroomParamsPatch, StrayParams } from '../../core/session';
import type { Ramp } from './rampModel';
import type { DisplaySettings } from '../state/state';

export interface StyleParams { clump: ClumpParams; frizz: FrizzParams; strays: StrayParams; fracture: FractureParams }
export type StyleGroup = keyof StyleParams;

type KeysOfType<T, V> = { [K in keyof T]-?: T[K] extends V ? K : never }[keyof T] & string;

export interface NumberBinding {
  kind: 'number';
  group: StyleGroup;
  key: string;
  label: string;
  /** The slider's range (lil-gui). */
  min: number;
  max: number;
  step: number;
  /** What the core accepts (its schema); typed or linked values are clamped to this, not to the slider. */
  coreMin: number;
  coreMax: number;
  integer: boolean;
}

export interface BooleanBinding { kind: 'boolean'; group: StyleGroup; key: string; label: string }

export type RampAxis = 't' | 'r';
export interface RampBinding { kind: 'ramp'; group: StyleGroup; key: string; title: string; axis: RampAxis }

export type StyleBinding = NumberBinding | BooleanBinding | RampBinding;

export interface StyleSection {
  title: string;
  group: StyleGroup;
  /** Open on start (the secondary folders start closed so Display stays in reach). */
  open: boolean;
  bindings: readonly StyleBinding[];
}

/** The core's range of a params key. */
function coreRange(key: string): [number, number] {
  const spec = paramSpec(CORE_SCHEMA, key);
  return [spec.min ?? 0, spec.max ?? 0];
}

function num<G extends StyleGroup>(
  group: G, key: KeysOfType<StyleParams[G], number>, label: string, [min, max, step]: [number, number, number],
): NumberBinding {
  const [coreMin, coreMax] = coreRange(`${group}.${key}`);
  const integer = paramSpec(CORE_SCHEMA, `${group}.${key}`).type === 'integer';
  return { kind: 'number', group, key, label, min, max, step, coreMin, coreMax, integer };
}

function bool<G extends StyleGroup>(group: G, key: KeysOfType<StyleParams[G], boolean>, label: string): BooleanBinding {
  return { kind: 'boolean', group, key, label };
}

function ramp<G extends StyleGroup>(group: G, key: KeysOfType<StyleParams[G], { keys: unknown }>, title: string, axis: RampAxis): RampBinding {
  return { kind: 'ramp', group, key, title, axis };
}

/** Seeds: the slider covers the same span as the strands' seed (the core takes up to 2^53 − 1). */
const SEED_RANGE: [number, number, number] = [0, 99999, 1];

/** The four folders, in panel order. Labels follow groom tools (XGen, Ornatrix, Blender hair nodes). */
export const STYLE_SECTIONS: readonly StyleSection[] = [
  {
    title: 'Clump', group: 'clump', open: true, bindings: [
      num('clump', 'count', 'count', [0, 64, 1]),
      num('clump', 'strength', 'strength', [0, 1, 0.01]),
      ramp('clump', 'profile', 'clump strength along the strand', 't'),
    ],
  },
  {
    title: 'Frizz (scraggle)', group: 'frizz', open: false, bindings: [
      num('frizz', 'amplitude', 'amplitude', [0, 1, 0.005]),
      num('frizz', 'frequency', 'frequency', [0, 32, 0.1]),
      ramp('frizz', 'profile', 'frizz amplitude along the strand', 't'),
    ],
  },
  {
    title: 'Strays', group: 'strays', open: false, bindings: [
      num('strays', 'percent', 'percent', [0, 20, 0.1]),
      ramp('strays', 'distribution', 'stray likelihood over radius', 'r'),
      num('strays', 'amount', 'amount', [0, 5, 0.01]),
      num('strays', 'noise', 'noise', [0, 1, 0.01]),
      num('strays', 'length', 'length', [-0.9, 3, 0.01]),
    ],
  },
  {
    title: 'Fracture', group: 'fracture', open: true, bindings: [
      bool('fracture', 'enabled', 'enabled'),
      num('fracture', 'cells', 'cells', [1, 32, 1]),
      num('fracture', 'seed', 'seed', SEED_RANGE),
      num('fracture', 'section', 'pattern section (root → tip)', [0, 1, 0.01]),
      num('fracture', 'separation', 'separation', [0, 0.95, 0.01]),
      num('fracture', 'taper', 'taper', [0, 1, 0.01]),
    ],
  },
];

/** Display toggles that live in the Fracture folder (viewer only, never regroom). */
export const FRACTURE_DISPLAY: ReadonlyArray<{ key: keyof DisplaySettings & ('fracturePattern' | 'subTubes'); label: string }> = [
  { key: 'fracturePattern', label: 'show pattern' },
  { key: 'subTubes', label: 'show sub-tubes' },
];

/** The per-tube cell override's slider (the same span as `cells`); coreMax from the core's schema. */
export const TUBE_CELLS_RANGE = { min: 1, max: 32, step: 1, coreMax: paramSpec(CORE_SCHEMA, 'fracture.tubeCells').max ?? 1 } as const;

export function bindingPath(b: StyleBinding): string {
  return `${b.group}.${b.key}`;
}

export function allBindings(): StyleBinding[] {
  return STYLE_SECTIONS.flatMap((s) => [...s.bindings]);
}

export function readBinding(params: StyleParams, b: StyleBinding): unknown {
  return (params[b.group] as unknown as Record<string, unknown>)[b.key];
}

/** A number as the core will take it: finite, rounded for integer keys, clamped to the core's range. */
export function coerceNumber(b: NumberBinding, value: unknown): number {
  const current = Number(value);
  const finite = Number.isFinite(current) ? current : b.min;
  const rounded = b.integer ? Math.round(finite) : finite;
  return Math.min(b.coreMax, Math.max(b.coreMin, rounded));
}

/** The patch that sets binding `b` to `value`: the whole nested object, copied, with one key changed. */
export function patchFor(params: StyleParams, b: StyleBinding, value: unknown): GroomParamsPatch {
  let v: unknown;
  if (b.kind === 'number') v = coerceNumber(b, value);
  else if (b.kind === 'boolean') v = Boolean(value);
  else v = rampParams(value as Ramp);
  const next = { ...(params[b.group] as unknown as Record<string, unknown>), [b.key]: v };
  return { [b.group]: next } as GroomParamsPatch;
}

function rampParams(r: Ramp): { keys: Array<[number, number]>; interp: 'linear' | 'smooth' } {
  return { keys: r.keys.map((k) => [k.x, k.y] as [number, number]), interp: r.interp };
}

// --- fracture extras ---------------------------------------------------------------------------------------------

/** "New pattern": the next seed (wrapping inside the core's range). */
export function nextPatternSeed(seed: number): number {
  const s = Number.isFinite(seed) ? Math.floor(seed) : 0;
  return s >= coreRange('fracture.seed')[1] || s < 0 ? 0 : s + 1;
}

/** K for one tube: its override, else the groom's `cells`. */
export function tubeCellsFor(fracture: FractureParams, tube: number): { cells: number; override: boolean } {
  const entry = fracture.tubeCells.find(([id]) => id === tube);
  return entry ? { cells: entry[1], override: true } : { cells: fracture.cells, override: false };
}

/** tubeCells with tube's override set to `cells` (null: removed), sorted by tube id as the core keeps them. */
export function withTubeCells(tubeCells: ReadonlyArray<[number, number]>, tube: number, cells: number | null): Array<[number, number]> {
  const rest = tubeCells.filter(([id]) => id !== tube).map(([id, k]) => [id, k] as [number, number]);
  if (cells !== null) {
    const k = Math.min(TUBE_CELLS_RANGE.coreMax, Math.max(1, Math.round(Number.isFinite(cells) ? cells : 1)));
    rest.push([tube, k]);
  }
  return rest.sort((a, b) => a[0] - b[0]);
}

/** The patch for a per-tube cell override (the whole fracture object replaced). */
export function tubeCellsPatch(params: Pick<GroomParams, 'fracture'>, tube: number, cells: number | null): GroomParamsPatch {
  return { fracture: { ...params.fracture, tubeCells: withTubeCells(params.fracture.tubeCells, tube, cells) } };
}
