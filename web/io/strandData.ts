// What the hair exporters need from the strand buffers beyond the raw arrays: a size check (a wrong-sized buffer
// would otherwise surface as NaN or `undefined` deep inside a file), the strands grouped by tube, and per-strand or
// per-point colours.
import type { StrandBuffers } from '../core/session';
import { expectedLength, STRAND_BUFFER_NAMES } from '../core/strandBuffers';

/** Strand buffers as exporters take them: `clump` may be missing (older files, synthetic data). */
export type ExportStrands = Omit<StrandBuffers, 'clump'> & { clump?: Uint32Array };

export type Rgb = readonly [number, number, number];

/**
 * A colour ramp over a strand's arc fraction t: point colour = strand colour × mix(root, tip, t), channel-wise.
 * {root: [1,1,1], tip: [1,1,1]} leaves the strand colour unchanged.
 */
export interface ColorGradient {
  root: Rgb;
  tip: Rgb;
}

/**
 * Strand flag bit (StrandBuffers.flags, strands.h kStrandPeriodic): the strand is a closed loop (a ring tube,
 * genus 1) — its last point connects back to its first, which is not repeated; t runs over [0, 1).
 */
export const STRAND_PERIODIC = 1 << 3;

/** Strand flag bit (strands.h kStrandStray): the style stage made the strand a stray. */
export const STRAND_STRAY = 1 << 1;

/** Is strand s a closed loop? (false when there are no flags) */
export function isPeriodicStrand(flags: ArrayLike<number> | undefined, s: number): boolean {
  return flags !== undefined && s < flags.length && (flags[s] & STRAND_PERIODIC) !== 0;
}

/** Fewer points than this is not a curve (a linear curve needs two vertices); such strands are not exported. */
export const MIN_CURVE_POINTS = 2;

/** Throws a RangeError naming the first buffer whose length does not match the strand and point counts. */
export function checkStrandBuffers(buffers: ExportStrands, colors?: Float32Array): void {
  const { offsets, positions } = buffers;
  if (offsets.length < 1) throw new RangeError('strand buffers: offsets must hold S + 1 values');
  const strands = offsets.length - 1;
  if (positions.length % 3 !== 0) throw new RangeError('strand buffers: positions length is not a multiple of 3');
  const points = positions.length / 3;
  if (offsets[0] !== 0 || offsets[strands] !== points) {
    throw new RangeError(`strand buffers: offsets must run from 0 to the point count ${points}`);
  }
  for (let s = 0; s < strands; s++) {
    if (offsets[s + 1] < offsets[s]) throw new RangeError(`strand buffers: offsets decrease at strand ${s}`);
  }
  const expect = (name: string, length: number, wanted: number) => {
    if (length !== wanted) throw new RangeError(`strand buffers: ${name} has ${length} values, expected ${wanted}`);
  };
  for (const name of STRAND_BUFFER_NAMES) {
    const buffer = buffers[name];
    if (name === 'positions' || name === 'offsets' || buffer === undefined) continue; // checked above; clump optional
    expect(name, buffer.length, expectedLength(name, strands, points));
  }
  if (colors) expect('colors', colors.length, 3 * strands);
}

export interface CurveGroup {
  id: number;
  /** Curve (strand) indices with this id, in buffer order. */
  curves: Uint32Array;
  /** Total points of those curves. */
  points: number;
}

/**
 * The curves (strands, guides) of at least MIN_CURVE_POINTS points grouped by id (`ids[c]`, default the curve's
 * index), ids ascending, curves in buffer order; ids left without a curve are absent.
 */
export function groupCurvesById(offsets: Uint32Array, ids: ArrayLike<number> | undefined): CurveGroup[] {
  const strands = Math.max(0, offsets.length - 1);
  const idOf = (s: number) => (ids ? ids[s] : s);
  const counts = new Map<number, { curves: number; points: number }>();
  for (let s = 0; s < strands; s++) {
    const n = offsets[s + 1] - offsets[s];
    if (n < MIN_CURVE_POINTS) continue;
    const entry = counts.get(idOf(s));
    if (entry) {
      entry.curves++;
      entry.points += n;
    } else {
      counts.set(idOf(s), { curves: 1, points: n });
    }
  }
  const sorted = [...counts.keys()].sort((a, b) => a - b);
  const groups = new Map<number, CurveGroup>();
  for (const id of sorted) {
    const c = counts.get(id)!;
    groups.set(id, { id, curves: new Uint32Array(c.curves), points: c.points });
  }
  const filled = new Map<number, number>();
  for (let s = 0; s < strands; s++) {
    if (offsets[s + 1] - offsets[s] < MIN_CURVE_POINTS) continue;
    const id = idOf(s);
    const k = filled.get(id) ?? 0;
    groups.get(id)!.curves[k] = s;
    filled.set(id, k + 1);
  }
  return sorted.map((id) => groups.get(id)!);
}

/** Channel c of the colour of point p of strand s (strand colour × gradient at t[p]). */
export function pointColor(
  strandColors: Float32Array,
  s: number,
  c: number,
  t: number,
  gradient: ColorGradient | undefined,
): number {
  const base = strandColors[3 * s + c];
  if (!gradient) return base;
  return base * (gradient.root[c] + (gradient.tip[c] - gradient.root[c]) * t);
}
