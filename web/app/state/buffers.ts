// Pure helpers over StrandBuffers used by the app shell: concatenation (progressive display while tubes stream in,
// and keeping a crashed tube's previous hair) and the automation stats record.
import type { GroomResult, TubeResult } from '../../core/groomService';
import type { StrandBuffers } from '../../core/session';

const PER_POINT = { positions: 3, t: 1, width: 1 } as const;
const PER_STRAND = { tube: 1, r: 1, theta: 1, flags: 1, rootUV: 2, color: 3, clump: 1 } as const;

/** Concatenate strand buffers in order (offsets rebased). */
export function concatBuffers(parts: StrandBuffers[]): StrandBuffers {
  let points = 0, strands = 0;
  for (const p of parts) { points += p.positions.length / 3; strands += Math.max(0, p.offsets.length - 1); }
  const out: StrandBuffers = {
    positions: new Float32Array(points * 3),
    offsets: new Uint32Array(strands + 1),
    tube: new Uint32Array(strands),
    r: new Float32Array(strands),
    theta: new Float32Array(strands),
    flags: new Uint32Array(strands),
    rootUV: new Float32Array(strands * 2),
    color: new Float32Array(strands * 3),
    clump: new Uint32Array(strands),
    t: new Float32Array(points),
    width: new Float32Array(points),
  };
  let pBase = 0, sBase = 0;
  for (const p of parts) {
    const np = p.positions.length / 3;
    const ns = Math.max(0, p.offsets.length - 1);
    for (const [key, size] of Object.entries(PER_POINT) as Array<[keyof typeof PER_POINT, number]>) {
      (out[key] as Float32Array).set(p[key].subarray(0, np * size), pBase * size);
    }
    for (const [key, size] of Object.entries(PER_STRAND) as Array<[keyof typeof PER_STRAND, number]>) {
      (out[key] as Float32Array | Uint32Array).set(p[key].subarray(0, ns * size) as never, sBase * size);
    }
    const base0 = p.offsets.length > 0 ? p.offsets[0] : 0;
    for (let s = 1; s <= ns; s++) out.offsets[sBase + s] = pBase + p.offsets[s] - base0;
    pBase += np;
    sBase += ns;
  }
  return out;
}

/** The buffers of these tube results, in tube order, skipping failed tubes. */
export function buffersOfTubes(tubes: TubeResult[]): StrandBuffers {
  return concatBuffers([...tubes].sort((a, b) => a.tube - b.tube).flatMap((t) => (t.buffers ? [t.buffers] : [])));
}

/** window.hairtubes.stats (see automation.ts). */
export interface AutomationStats {
  tubes: number;
  groomedTubes: number;
  strands: number;
  points: number;
  errors: Array<{ tube: number; code: string; message: string }>;
  ms: { operators: number; field: number; rings: number; strands: number; buffers: number; wall: number };
  checksum: string;
}

export function automationStats(result: GroomResult, wallMs: number): AutomationStats {
  const { stats } = result;
  const sum = { operators: 0, field: 0, rings: 0, strands: 0 };
  const errors: AutomationStats['errors'] = [];
  for (const t of stats.tubes) {
    sum.operators += t.ms?.operators ?? 0;
    sum.field += t.ms?.field ?? 0;
    sum.rings += t.ms?.rings ?? 0;
    sum.strands += t.ms?.strands ?? 0;
    if (t.status !== 'ok') errors.push({ tube: t.id, code: t.status, message: t.message ?? t.status });
  }
  for (const crash of result.crashes) {
    if (!errors.some((e) => e.tube === crash.tube)) errors.push({ tube: crash.tube, code: 'worker-crash', message: crash.message });
  }
  errors.sort((a, b) => a.tube - b.tube);
  return {
    tubes: stats.totals.tubes,
    groomedTubes: stats.totals.groomed,
    strands: stats.totals.strands,
    points: stats.totals.points,
    errors,
    ms: { ...sum, buffers: stats.totals.ms.buffers ?? 0, wall: wallMs },
    checksum: stats.checksum,
  };
}
