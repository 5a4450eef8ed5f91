// Merging per-tube results (streamed by the workers of the pool) into the one groom the CLI would produce: strand
// buffers concatenated in tube order, the stats record summed, and the checksum over the concatenated positions —
// so the app's checksum equals `hairtubes --stats` for the same mesh and parameters.
import type { TubeResult } from './groomService';
import { positionsChecksum } from './checksum';
import type { GroomStats, StageCounters, StrandBuffers, TubeReport, TubeStats } from './session';
import { concatBuffers } from './strandBuffers';

export interface MergeInfo {
  /** Stage counters to report (the pool sums its workers'); zeros when absent. */
  counters?: StageCounters;
  /** Milliseconds of the mesh load (reported as totals.ms.load). */
  loadMs?: number;
  /** Wall-clock milliseconds of the whole groom (totals.ms.run); the sum of the tube stages when absent. */
  runMs?: number;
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

/** Merge per-tube results (any order, one per tube) into one stats record and one set of buffers, in tube order. */
export function mergeTubeResults(
  results: readonly TubeResult[],
  info: MergeInfo = {},
): { tubes: TubeResult[]; stats: GroomStats; buffers: StrandBuffers } {
  const t0 = now();
  const tubes = [...results].sort((a, b) => a.tube - b.tube);
  const groomed = tubes.filter((r) => r.stats.status === 'ok' && r.buffers !== undefined);
  const buffers = concatBuffers(groomed.map((r) => r.buffers as StrandBuffers));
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
    checksum: positionsChecksum(buffers.positions),
    counters: info.counters ?? zeroCounters(),
  };
  return { tubes, stats, buffers };
}

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}
