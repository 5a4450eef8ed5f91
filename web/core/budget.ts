// The strand memory check, in the page, before a groom starts: the core refuses a groom over limits.strandMemory
// only once a worker meets it (each worker checks its own share of the tubes, after their rings), and by then the
// hair on screen has gone. So the page asks first, with the core's own arithmetic (pipeline.cpp, checkStrandMemory)
// over the whole groom, as the CLI sees it: a params change over the budget is refused like an out-of-range value,
// with the same message, and the params and the hair stay as they were.
import type { GroomParams } from './params';
import type { TubeStats } from './session';

// pipeline.cpp's kStrandBytesPerPoint and kStrandBytesPerStrand: a tube's strand set plus its share of the
// assembled buffers, the two copies a groom holds.
const BYTES_PER_POINT = (3 + 1 + 1) * 4 * 2;
const BYTES_PER_STRAND = (2 + 2 + 3) * 4 * 2 + (1 + 1) * 4 * 2 + (1 + 1) * 4;

/** What the last groom knew of a tube: enough to scale its strands and points to new params. */
export type TubeShape = Pick<TubeStats, 'id' | 'status' | 'class' | 'rings' | 'strands' | 'points'>;

export interface StrandPlan {
  bytes: number;
  tubes: number;
  strands: number;
  minPoints: number;
  maxPoints: number;
}

/**
 * The strand memory `params` would need for the tubes of the last groom (`groomedWith` its params). Tubes that did
 * not groom are left out (the core checks them when they do); so is everything when nothing groomed yet.
 */
export function planStrands(params: GroomParams, groomedWith: GroomParams, tubes: readonly TubeShape[]): StrandPlan {
  const plan: StrandPlan = { bytes: 0, tubes: 0, strands: 0, minPoints: Infinity, maxPoints: 0 };
  const U = Math.max(1, params.upsample);
  for (const t of tubes) {
    if (t.status !== 'ok' || !(t.strands > 0)) continue;
    let strands: number, pointsPerStrand: number;
    if (t.class === 'branching') {
      // Hairs per root × roots, each path as long as it was (in ring intervals) at the new upsampling.
      strands = (t.strands / Math.max(1, groomedWith.hairsPerTube)) * params.hairsPerTube;
      const intervals = (t.points / t.strands - 1) / Math.max(1, groomedWith.upsample);
      pointsPerStrand = Math.round(intervals * U + 1);
    } else {
      // isolines "auto" keeps the ring count it chose (it depends on the tube, not on these params).
      const N = typeof params.isolines === 'number' ? params.isolines : t.rings;
      strands = params.hairsPerTube;
      pointsPerStrand = t.class === 'ring' ? N * U : (N - 1) * U + 1;
    }
    plan.bytes += strands * (pointsPerStrand * BYTES_PER_POINT + BYTES_PER_STRAND);
    plan.tubes += 1;
    plan.strands += strands;
    plan.minPoints = Math.min(plan.minPoints, pointsPerStrand);
    plan.maxPoints = Math.max(plan.maxPoints, pointsPerStrand);
  }
  return plan;
}

/** "9.4 GB", "120 MB" (decimal units, as the limit is given), as the core writes them. */
export function bytesText(bytes: number): string {
  const units = ['bytes', 'kB', 'MB', 'GB', 'TB', 'PB'];
  let u = 0;
  while (bytes >= 1000 && u < units.length - 1) { bytes /= 1000; u++; }
  return `${u === 0 || bytes >= 10 ? Math.round(bytes) : bytes.toFixed(1)} ${units[u]}`;
}

/** The refusal for `params` over the budget (the core's wording), or null when the groom fits. */
export function strandBudgetRefusal(params: GroomParams, groomedWith: GroomParams, tubes: readonly TubeShape[]): string | null {
  const plan = planStrands(params, groomedWith, tubes);
  const limit = params.limits.strandMemory * 1e9;
  if (plan.tubes === 0 || plan.bytes <= limit) return null;
  const count = (n: number) => Math.round(n).toLocaleString('en-US');
  const points = `${plan.minPoints === plan.maxPoints ? '' : 'up to '}${count(plan.maxPoints)} points`;
  const evenHairs = plan.strands === plan.tubes * params.hairsPerTube;
  const hairs = evenHairs ? `${count(params.hairsPerTube)} hairs` : `${count(plan.strands / plan.tubes)} hairs on average`;
  return `groom needs ${bytesText(plan.bytes)} of strand buffers (${count(plan.tubes)} ${plan.tubes === 1 ? 'tube' : 'tubes'} × ${hairs} × ${points}); ` +
    `the limit is ${bytesText(limit)} (limits.strandMemory) — lower hairs per tube or isolines`;
}
