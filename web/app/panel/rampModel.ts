// The density ramp as an editable curve (docs/method.md §7): a pure model the widget draws and edits, and the exact
// evaluation the core uses (wasm/src/strands/ramp.cpp), so what the widget shows is what the strands get.
//
// Keys are kept sorted by x; the first key is pinned at x = 0 and the last at x = 1 (their y is free), so there
// are always ≥ 2 keys and the curve covers the whole cross-section. y is clamped to [0, 1] (shown as density).
import type { RampParams } from '../../core/session';

export type Interp = 'linear' | 'smooth';
export interface RampKey { x: number; y: number }
export interface Ramp { keys: RampKey[]; interp: Interp }

/** The core accepts at most 64 keys per ramp (params.cpp). */
export const MAX_KEYS = 64;
/** Interior keys never sit exactly on another key's x (a zero-width step is legal but impossible to grab). */
const MIN_GAP = 1e-3;

const clamp01 = (v: number): number => (Number.isFinite(v) ? Math.min(1, Math.max(0, v)) : 0);

export function createRamp(keys: ReadonlyArray<RampKey | [number, number]> = [[0, 1], [1, 1]], interp: Interp = 'linear'): Ramp {
  return normalize({ keys: keys.map((k) => (Array.isArray(k) ? { x: k[0], y: k[1] } : { x: k.x, y: k.y })), interp });
}

/**
 * Sort, clamp, and pin the ends: the first key moves to x = 0 and the last to x = 1; with fewer than 2 keys the
 * missing end is added with the neighbour's y.
 */
export function normalize(ramp: Ramp): Ramp {
  const keys = ramp.keys
    .filter((k) => Number.isFinite(k.x) && Number.isFinite(k.y))
    .map((k) => ({ x: clamp01(k.x), y: clamp01(k.y) }))
    .sort((a, b) => a.x - b.x);
  if (keys.length === 0) keys.push({ x: 0, y: 1 }, { x: 1, y: 1 });
  if (keys.length === 1) keys.push({ x: 1, y: keys[0].y });
  keys[0].x = 0;
  keys[keys.length - 1].x = 1;
  while (keys.length > MAX_KEYS) keys.splice(keys.length - 2, 1);
  return { keys, interp: ramp.interp === 'smooth' ? 'smooth' : 'linear' };
}

function isEnd(ramp: Ramp, index: number): boolean {
  return index === 0 || index === ramp.keys.length - 1;
}

/** Add a key at (x, y); returns the new ramp and the new key's index (-1 when the ramp is full). */
export function addKey(ramp: Ramp, x: number, y: number): { ramp: Ramp; index: number } {
  if (ramp.keys.length >= MAX_KEYS) return { ramp, index: -1 };
  const cx = Math.min(1 - MIN_GAP, Math.max(MIN_GAP, clamp01(x)));
  const keys = ramp.keys.map((k) => ({ ...k }));
  let index = keys.findIndex((k) => k.x > cx);
  if (index <= 0) index = keys.length - 1;
  keys.splice(index, 0, { x: cx, y: clamp01(y) });
  return { ramp: { keys, interp: ramp.interp }, index };
}

/** Add a key on the curve at x (its y is the current value there). */
export function addKeyOnCurve(ramp: Ramp, x: number): { ramp: Ramp; index: number } {
  return addKey(ramp, x, evaluate(ramp, x));
}

/**
 * Move key `index` to (x, y). End keys keep their x; interior keys stay strictly between their neighbours (a key
 * never jumps over another, so the dragged index stays valid during a drag).
 */
export function moveKey(ramp: Ramp, index: number, x: number, y: number): Ramp {
  if (index < 0 || index >= ramp.keys.length) return ramp;
  const keys = ramp.keys.map((k) => ({ ...k }));
  const key = keys[index];
  key.y = clamp01(y);
  if (!isEnd(ramp, index)) {
    const lo = keys[index - 1].x + MIN_GAP;
    const hi = keys[index + 1].x - MIN_GAP;
    key.x = lo <= hi ? Math.min(hi, Math.max(lo, clamp01(x))) : 0.5 * (keys[index - 1].x + keys[index + 1].x);
  }
  return { keys, interp: ramp.interp };
}

/** Remove key `index`; the pinned end keys (and so the last 2 keys) cannot be removed. */
export function removeKey(ramp: Ramp, index: number): Ramp {
  if (index < 0 || index >= ramp.keys.length || isEnd(ramp, index) || ramp.keys.length <= 2) return ramp;
  const keys = ramp.keys.filter((_, i) => i !== index).map((k) => ({ ...k }));
  return { keys, interp: ramp.interp };
}

export function setInterp(ramp: Ramp, interp: Interp): Ramp {
  return { keys: ramp.keys.map((k) => ({ ...k })), interp };
}

// --- evaluation: a line-for-line port of wasm/src/strands/ramp.cpp -------------------------------------------------------

/** Fritsch–Carlson tangent at key k (keys sorted, ≥ 2): mean secant, 0 at an extremum, limited to 3× the smaller. */
function tangentAt(keys: readonly RampKey[], k: number): number {
  const n = keys.length;
  let hasL = false, hasR = false, dl = 0, dr = 0;
  if (k > 0) {
    const h = keys[k].x - keys[k - 1].x;
    if (h > 0) { hasL = true; dl = (keys[k].y - keys[k - 1].y) / h; }
  }
  if (k + 1 < n) {
    const h = keys[k + 1].x - keys[k].x;
    if (h > 0) { hasR = true; dr = (keys[k + 1].y - keys[k].y) / h; }
  }
  if (hasL && hasR) {
    if (dl * dr <= 0) return 0;
    const m = 0.5 * (dl + dr);
    const lim = 3.0 * Math.min(Math.abs(dl), Math.abs(dr));
    return Math.abs(m) > lim ? (m > 0 ? lim : -lim) : m;
  }
  if (hasL) return dl;
  if (hasR) return dr;
  return 0;
}

/** The ramp's value at x (clamped to the end keys outside them), exactly as the core's Ramp::eval. */
export function evaluate(ramp: Ramp, x: number): number {
  const keys = ramp.keys;
  if (keys.length === 0) return 1.0;
  if (!(x > keys[0].x)) return keys[0].y; // also NaN
  if (x >= keys[keys.length - 1].x) return keys[keys.length - 1].y;
  // Segment i with keys[i].x ≤ x < keys[i+1].x (upper_bound − 1).
  let i = 0;
  while (i + 1 < keys.length && keys[i + 1].x <= x) i++;
  const x0 = keys[i].x, x1 = keys[i + 1].x;
  const y0 = keys[i].y, y1 = keys[i + 1].y;
  const h = x1 - x0;
  const s = (x - x0) / h;
  if (ramp.interp === 'linear') return y0 + (y1 - y0) * s;
  const m0 = tangentAt(keys, i), m1 = tangentAt(keys, i + 1);
  const s2 = s * s, s3 = s2 * s;
  const h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1;
}

/** `samples + 1` evenly spaced values over [0, 1], for drawing. */
export function sampleCurve(ramp: Ramp, samples = 128): Float64Array {
  const out = new Float64Array(samples + 1);
  for (let i = 0; i <= samples; i++) out[i] = evaluate(ramp, i / samples);
  return out;
}

// --- presets -------------------------------------------------------------------------------------------------------

export type PresetName = 'uniform' | 'dense core' | 'hollow shell' | 'soft edge';

export const PRESETS: Record<PresetName, Ramp> = {
  'uniform': { keys: [{ x: 0, y: 1 }, { x: 1, y: 1 }], interp: 'linear' },
  'dense core': { keys: [{ x: 0, y: 1 }, { x: 0.5, y: 0.6 }, { x: 1, y: 0.1 }], interp: 'smooth' },
  'hollow shell': { keys: [{ x: 0, y: 0 }, { x: 0.6, y: 0.05 }, { x: 0.85, y: 1 }, { x: 1, y: 1 }], interp: 'smooth' },
  'soft edge': { keys: [{ x: 0, y: 1 }, { x: 0.7, y: 1 }, { x: 1, y: 0.15 }], interp: 'smooth' },
};

export function preset(name: PresetName): Ramp {
  const p = PRESETS[name];
  return { keys: p.keys.map((k) => ({ ...k })), interp: p.interp };
}

// --- the params form `{keys: [[x, y], ...], interp}` ----------------------------------------------------------------

export function toParams(ramp: Ramp): RampParams {
  return { keys: ramp.keys.map((k) => [k.x, k.y] as [number, number]), interp: ramp.interp };
}

export function fromParams(params: RampParams | undefined | null): Ramp {
  if (!params || !Array.isArray(params.keys)) return preset('uniform');
  return createRamp(params.keys, params.interp === 'smooth' ? 'smooth' : 'linear');
}

export function rampEquals(a: Ramp, b: Ramp): boolean {
  return a.interp === b.interp && a.keys.length === b.keys.length &&
    a.keys.every((k, i) => k.x === b.keys[i].x && k.y === b.keys[i].y);
}
