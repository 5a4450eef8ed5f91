// Huge tubes split over workers (pool.ts). The pool's shares give each worker whole tubes, balanced by cost; a mesh
// of fewer tubes than workers would keep some workers idle while one styles a whole tube (a one-tube mesh at
// 200,000 hairs: 6.4 M points on one worker of four). Such a tube is split into parts of its strands (session.ts
// RunOptions.part): every worker of the tube loads it, solves its field and builds its strands (a part's strands
// are cut from the whole set, so its floats are the whole run's), then styles and copies only its part. The style and the copy-out — what a
// style slider costs — are shared; the field and the strands are not. The parts of a tube come back as separate
// results and are joined here, in part order, into the one TubeResult a single worker would have sent: byte for
// byte, so the merge and its checksum cannot tell.
import type { TubeResult } from './groomService';
import type { TubePart } from './protocol';
import type { StrandBuffers, TubeStats } from './session';
import { STRAND_BUFFER_NAMES } from './strandBuffers';
import type { PositionsBox } from './positionsBox';

/** A part has at least this many strands by default (PoolOptions.minPartStrands): a smaller one is not worth a worker. */
export const MIN_PART_STRANDS = 4096;

/**
 * Every worker of a split tube holds its strands whole (16 bytes a point: positions and t), so a tube is split into
 * no more parts than keep those copies together under this many points (512 MB): 200,000 hairs of 32 points split
 * four ways are 410 MB; at 125 points a strand (upsample 4) such a tube is not split at all.
 */
export const MAX_SPLIT_POINTS = 32 * 1024 * 1024;

/** Each worker's tubes in tube order, and the parts among them: slot share index → tube → its part. */
export interface TubeShares {
  shares: number[][];
  parts: Array<Record<number, TubePart>>;
}

/**
 * How many parts each tube's strands are split into, by the strands' costs (hairs × points per strand: what a
 * restyle costs, and what a part divides; the field is solved whole in every worker of the tube): ⌊workers × its
 * share of the strands⌋, at most hairs / minPartStrands and MAX_SPLIT_POINTS / its points, at least 1. With every
 * tube's hairs alike that is ⌊workers / tubes⌋: only a mesh of fewer tubes than workers is split, so every worker
 * has strands to style.
 */
export function partCounts(strandCosts: readonly number[], hairs: number, workers: number, minPartStrands = MIN_PART_STRANDS): number[] {
  const total = strandCosts.reduce((a, c) => a + c, 0);
  const byHairs = Math.floor(hairs / Math.max(1, minPartStrands));
  return strandCosts.map((cost) => {
    if (workers <= 1 || total <= 0) return 1;
    const byMemory = Math.floor(MAX_SPLIT_POINTS / Math.max(1, cost));
    return Math.max(1, Math.min(workers, byHairs, byMemory, Math.floor((workers * cost) / total)));
  });
}

/**
 * The shares with each split tube's parts added: part 0 stays with the worker its whole tube has in `base` (the
 * cost split of the mesh's first groom, so no tube moves and every cache stays warm), parts 1… go to the least
 * loaded workers that hold no part of it yet (ties: lower index), biggest tube first (ties: lower id). A tube's
 * load is its cost / its parts on each of its workers.
 */
export function splitTubes(base: readonly (readonly number[])[], costs: readonly number[], counts: readonly number[]): TubeShares {
  const workers = base.length;
  const shares = base.map((share) => [...share]);
  const parts: Array<Record<number, TubePart>> = base.map(() => ({}));
  const load = new Array<number>(workers).fill(0);
  const owner = new Map<number, number>();
  base.forEach((share, w) => {
    for (const t of share) {
      owner.set(t, w);
      load[w] += costs[t] / (counts[t] ?? 1);
    }
  });
  const split = costs.map((c, t) => [c, t] as const).filter(([, t]) => (counts[t] ?? 1) > 1 && owner.has(t))
    .sort((a, b) => b[0] - a[0] || a[1] - b[1]);
  for (const [cost, tube] of split) {
    const of = Math.min(counts[tube], workers);  // a part per worker at most, so every part has one
    const holders = [owner.get(tube)!];
    parts[holders[0]][tube] = { index: 0, of };
    for (let index = 1; index < of; index++) {
      let best = -1;
      for (let w = 0; w < workers; w++) {
        if (holders.includes(w)) continue;
        if (best < 0 || load[w] < load[best]) best = w;
      }
      holders.push(best);
      load[best] += cost / of;
      shares[best].push(tube);
      parts[best][tube] = { index, of };
    }
  }
  for (const share of shares) share.sort((a, b) => a - b);
  return { shares, parts };
}

/**
 * The parts of one tube joined in part order into its result (TubeResult): the strand arrays concatenated (offsets
 * carried on; the parts' t and width patches as one, pool.ts fillHeld), the stats the first part's with the strands, points and strays summed and the style's time too
 * (each part styled its own strands; the other stages ran whole in every part's worker: their longest), the box
 * the join of theirs, the debug layers and descriptions the first part's (only it sends them). A failed part fails
 * the tube with its status.
 */
export function joinParts(tube: number, parts: readonly TubeResult[]): TubeResult {
  const failed = parts.find((p) => p.stats.status !== 'ok' || !p.buffers);
  if (failed) return { tube, stats: failed.stats };
  const buffers = parts.map((p) => p.buffers as StrandBuffers);
  const joined: Record<string, Float32Array | Uint32Array> = {};
  for (const name of STRAND_BUFFER_NAMES) {
    if (name !== 'offsets') joined[name] = concatenated(buffers.map((b) => b[name]));
  }
  const strands = buffers.reduce((n, b) => n + b.offsets.length - 1, 0);
  const offsets = new Uint32Array(strands + 1);
  let strandAt = 0;
  let pointAt = 0;
  for (const b of buffers) {
    for (let k = 1; k < b.offsets.length; k++) offsets[strandAt + k] = pointAt + b.offsets[k];
    strandAt += b.offsets.length - 1;
    pointAt += b.offsets[b.offsets.length - 1] ?? 0;
  }
  joined.offsets = offsets;
  const first = parts[0];
  const ms = { ...first.stats.ms };
  for (const key of Object.keys(ms) as Array<keyof TubeStats['ms']>) {
    const values = parts.map((p) => p.stats.ms[key] ?? 0);
    ms[key] = key === 'style' ? values.reduce((a, v) => a + v, 0) : Math.max(...values);
  }
  const stats: TubeStats = {
    ...first.stats,
    strands,
    points: pointAt,
    strays: parts.reduce((n, p) => n + p.stats.strays, 0),
    ms,
  };
  const out: TubeResult = { tube, stats, buffers: joined as unknown as StrandBuffers };
  const patched = parts.filter((p) => p.timesPatch);
  if (patched.length > 0) {
    // The parts' patches as one over the tube's strands (each part's count from its first strand).
    const strandsOf = (k: number) => buffers.slice(0, k).reduce((n, b) => n + b.offsets.length - 1, 0);
    const list = parts.flatMap((p, k) => (p.timesPatch ? [{ patch: p.timesPatch, from: strandsOf(k) }] : []));
    const n = list.reduce((a, { patch }) => a + patch.strands.length, 0);
    const strandsOut = new Uint32Array(n);
    let at = 0;
    for (const { patch, from } of list) {
      for (let k = 0; k < patch.strands.length; k++) strandsOut[at + k] = patch.strands[k] + from;
      at += patch.strands.length;
    }
    out.timesPatch = {
      strands: strandsOut,
      t: concatenated(list.map((e) => e.patch.t)) as Float32Array,
      width: concatenated(list.map((e) => e.patch.width)) as Float32Array,
    };
  }
  const boxes = parts.map((p) => p.positionsBox);
  if (boxes.every((b): b is PositionsBox => b !== undefined)) {
    const box = [...boxes[0]] as PositionsBox;
    for (const b of boxes) {
      for (let c = 0; c < 3; c++) {
        box[c] = Math.min(box[c], b[c]);
        box[c + 3] = Math.max(box[c + 3], b[c + 3]);
      }
    }
    out.positionsBox = box;
  }
  if (first.debug) out.debug = first.debug;
  if (first.expansion) out.expansion = first.expansion;
  return out;
}

/**
 * The arrays one after another: a view over them when they already lie so in one buffer (the held slices of the
 * last merge a restyle's parts left out: pool.ts fillHeld), else a copy.
 */
function concatenated(arrays: ReadonlyArray<Float32Array | Uint32Array>): Float32Array | Uint32Array {
  const length = arrays.reduce((n, a) => n + a.length, 0);
  const first = arrays[0];
  const adjacent = arrays.every((a, k) => a.buffer === first.buffer && a.constructor === first.constructor &&
    (k === 0 || a.byteOffset === arrays[k - 1].byteOffset + arrays[k - 1].byteLength));
  if (adjacent && arrays.length > 1) {
    return first instanceof Float32Array ? new Float32Array(first.buffer, first.byteOffset, length) : new Uint32Array(first.buffer, first.byteOffset, length);
  }
  if (arrays.length === 1) return first;
  const out = first instanceof Float32Array ? new Float32Array(length) : new Uint32Array(length);
  let at = 0;
  for (const a of arrays) {
    out.set(a, at);
    at += a.length;
  }
  return out;
}
