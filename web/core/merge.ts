// Merging per-tube results (streamed by the workers of the pool) into the one groom the CLI would produce: strand
// buffers concatenated in tube order, the stats record summed, and the checksum over the concatenated positions —
// so the app's checksum equals `hairtubes --stats` for the same mesh and parameters.
// The merge of a big groom (1,000 tubes, millions of points) is several passes over all points, so it is written
// as steps: mergeTubeResults runs them at once, mergeTubeResultsInSlices gives the event loop a turn whenever a
// slice of work took sliceMs, so the page never freezes on it (issue 12: no main-thread task over 200 ms).
import type { TubeResult } from './groomService';
import { FNV1A32_START, fnv1a32Update, formatChecksum } from './checksum';
import type { GroomStats, StageCounters, StrandBuffers, TubeReport, TubeStats } from './session';
import { frameOf, type GroomFrame } from './frame';
import { allocateBuffer, applyTimesPatch, bufferFromSpare, expectedLength, STRAND_BUFFER_NAMES } from './strandBuffers';
import { isPositionsBox, joinBoxes, rememberBox } from './positionsBox';

export interface MergeInfo {
  /** Stage counters to report (the pool sums its workers'); zeros when absent. */
  counters?: StageCounters;
  /** Milliseconds of the mesh load (reported as totals.ms.load). */
  loadMs?: number;
  /** Wall-clock milliseconds of the whole groom (totals.ms.run); the sum of the tube stages when absent. */
  runMs?: number;
  /** The groom frame of the loaded mesh (every worker loads the whole mesh, so all agree); identity when absent. */
  frame?: GroomFrame;
  /** The loaded mesh's own warnings (its validation report's), carried into the stats as the CLI's are; none when absent. */
  warnings?: readonly string[];
  /**
   * Arrays to use as they are instead of concatenating the tubes' (the pool's: a previous merge's, which no tube
   * changed since); each must have the merged length, else it is concatenated as usual.
   */
  reuse?: Partial<StrandBuffers>;
  /**
   * Arrays nothing reads any more (the pool's: a merge of the groom before the one on screen) to write the
   * concatenation into instead of fresh ones (bufferFromSpare); ignored where too small or of another type.
   */
  spare?: Partial<StrandBuffers>;
  /**
   * The FNV-1a state after hashing reuse.positions (the pool hashed them as the tubes arrived); only with
   * reuse.positions, which it must describe.
   */
  positionsHash?: number;
}

export function zeroCounters(): StageCounters {
  return { loads: 0, operators: 0, eigenSolves: 0, fields: 0, rings: 0, strands: 0, styles: 0, buffers: 0 };
}

export function sumCounters(list: Iterable<StageCounters>): StageCounters {
  const out = zeroCounters();
  for (const c of list) {
    for (const key of Object.keys(out) as Array<keyof StageCounters>) out[key] += c[key] ?? 0;
  }
  return out;
}

/** Stats for a tube that produced nothing (a worker crash, a failed request). */
export function failedTubeStats(id: number, code: string, message: string, report?: TubeReport): TubeStats {
  return {
    id,
    status: code,
    message,
    class: report?.class ?? 'unknown',
    vertices: report?.vertices ?? 0,
    faces: report?.faces ?? 0,
    eigenvalues: [],
    field: null,
    chosenEigenvector: 0,
    flipped: false,
    rings: 0,
    strands: 0,
    points: 0,
    strays: 0,
    subTubes: 0,
    warnings: [],
    ms: { operators: 0, field: 0, rings: 0, strands: 0, style: 0 },
    diagnostics: null,
  };
}

export interface Merged {
  tubes: TubeResult[];
  stats: GroomStats;
  buffers: StrandBuffers;
}

/** Merge per-tube results (any order, one per tube) into one stats record and one set of buffers, in tube order. */
export function mergeTubeResults(results: readonly TubeResult[], info: MergeInfo = {}): Merged {
  const steps = mergeSteps(results, info);
  for (;;) {
    const step = steps.next();
    if (step.done) return step.value;
  }
}

export interface SliceOptions {
  /** Work this long before giving the event loop a turn; default 25 ms. */
  sliceMs?: number;
  /** Resolves after other tasks had their turn (default: a macrotask, handler.ts). */
  yieldToEventLoop: () => Promise<void>;
}

/** mergeTubeResults in slices of about sliceMs each, with the event loop's turn between them. Same result. */
export async function mergeTubeResultsInSlices(results: readonly TubeResult[], info: MergeInfo, options: SliceOptions): Promise<Merged> {
  const sliceMs = options.sliceMs ?? 25;
  const steps = mergeSteps(results, info);
  let sliceStart = now();
  let paused = 0;
  for (;;) {
    const step = steps.next();
    if (step.done) {
      // The merge's own time, not the time other tasks took between the slices.
      step.value.stats.totals.ms.buffers -= paused;
      return step.value;
    }
    if (now() - sliceStart >= sliceMs) {
      const before = now();
      await options.yieldToEventLoop();
      paused += now() - before;
      sliceStart = now();
    }
  }
}

/** Bytes hashed per step (about a millisecond of FNV-1a). */
const HASH_STEP = 1 << 20;

/** The merge as a generator: it yields after each unit of work (a tube's copy, a slice of the checksum). */
function* mergeSteps(results: readonly TubeResult[], info: MergeInfo): Generator<void, Merged, void> {
  const t0 = now();
  const tubes = [...results].sort((a, b) => a.tube - b.tube);
  const groomed = tubes.filter((r) => r.stats.status === 'ok' && r.buffers !== undefined);
  const parts = groomed.map((r) => r.buffers as StrandBuffers);
  const counts = parts.map((p) => ({ strands: Math.max(0, p.offsets.length - 1), points: p.positions.length / 3 }));
  const S = counts.reduce((n, c) => n + c.strands, 0);
  const P = counts.reduce((n, c) => n + c.points, 0);
  // Concatenated in tube order, offsets rebased: strandBuffers.concatBuffers, one tube per step.
  const out = {} as Record<keyof StrandBuffers, Float32Array | Uint32Array>;
  const reused = new Set<keyof StrandBuffers>();
  const patched = groomed.some((r) => r.timesPatch !== undefined);
  for (const name of STRAND_BUFFER_NAMES) {
    const given = info.reuse?.[name];
    if (given && given.length === expectedLength(name, S, P) && !(patched && (name === 't' || name === 'width'))) {
      out[name] = given;
      reused.add(name);
    } else {
      const length = expectedLength(name, S, P);
      out[name] = bufferFromSpare(name, length, info.spare?.[name]) ?? allocateBuffer(name, length);
    }
  }
  if (!reused.has('offsets') && out.offsets.length > 0) out.offsets[0] = 0;  // a spare array is not zeroed
  const at = Object.fromEntries(STRAND_BUFFER_NAMES.map((n) => [n, 0])) as Record<keyof StrandBuffers, number>;
  let strandAt = 0;
  let pointBase = 0;
  for (let i = 0; i < parts.length; i++) {
    const p = parts[i];
    for (const name of STRAND_BUFFER_NAMES) {
      if (name === 'offsets' || reused.has(name)) continue;
      const n = expectedLength(name, counts[i].strands, counts[i].points);
      out[name].set(p[name].subarray(0, n), at[name]);
      at[name] += n;
    }
    // A tube whose worker sent only its strays' t and width: they go over its held ones, copied in above.
    const patch = groomed[i].timesPatch;
    if (patch) applyTimesPatch(patch, p.offsets, out.t as Float32Array, out.width as Float32Array, pointBase);
    const first = p.offsets.length > 0 ? p.offsets[0] : 0;
    const offsets = out.offsets;
    if (reused.has('offsets')) strandAt += Math.max(0, p.offsets.length - 1);
    else for (let k = 1; k < p.offsets.length; k++) offsets[++strandAt] = pointBase + p.offsets[k] - first;
    pointBase += counts[i].points;
    yield;
  }
  // What a short part left unwritten is zeros, as in a fresh array (a spare one holds an older groom's values).
  for (const name of STRAND_BUFFER_NAMES) {
    if (name !== 'offsets' && !reused.has(name) && at[name] < out[name].length) out[name].fill(0, at[name]);
  }
  const buffers = out as unknown as StrandBuffers;
  // The tubes' boxes joined are the merged positions' box: the viewer frames and culls by it without a pass.
  if (groomed.every((r) => isPositionsBox(r.positionsBox))) rememberBox(buffers.positions, joinBoxes(groomed.map((r) => r.positionsBox!)));
  let hash = FNV1A32_START;
  if (reused.has('positions') && info.positionsHash !== undefined) {
    hash = info.positionsHash;
  } else {
    const bytes = new Uint8Array(buffers.positions.buffer, buffers.positions.byteOffset, buffers.positions.byteLength);
    for (let from = 0; from < bytes.length; from += HASH_STEP) {
      hash = fnv1a32Update(hash, bytes.subarray(from, Math.min(bytes.length, from + HASH_STEP)));
      yield;
    }
  }
  const ms = { operators: 0, field: 0, rings: 0, strands: 0, style: 0, segments: 0 };
  let strands = 0;
  let points = 0;
  for (const r of tubes) {
    ms.operators += r.stats.ms.operators;
    ms.field += r.stats.ms.field;
    ms.rings += r.stats.ms.rings;
    ms.strands += r.stats.ms.strands;
    ms.style += r.stats.ms.style ?? 0;
    ms.segments += r.stats.ms.segments ?? 0;
  }
  for (const r of groomed) {
    strands += r.stats.strands;
    points += r.stats.points;
  }
  const buffersMs = now() - t0;
  const stats: GroomStats = {
    tubes: tubes.map((r) => r.stats),
    totals: {
      tubes: tubes.length,
      groomed: groomed.length,
      failed: tubes.length - groomed.length,
      strands,
      points,
      ms: {
        load: info.loadMs ?? 0,
        ...ms,
        buffers: buffersMs,
        run: info.runMs ?? ms.operators + ms.field + ms.rings + ms.strands + ms.style + ms.segments + buffersMs,
      },
    },
    checksum: formatChecksum(hash),
    counters: info.counters ?? zeroCounters(),
    frame: frameOf(info),
    warnings: [...(info.warnings ?? [])],
  };
  return { tubes, stats, buffers };
}

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}
