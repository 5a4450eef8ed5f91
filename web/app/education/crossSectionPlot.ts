// Figure 5 of the paper for one tube: its strands in the unit disc of cross-section coordinates
// (x, y) = (r cos θ, r sin θ) (docs/method.md §7; the outer strands on the circle), the density ramp ρ(r), and a radial
// histogram of the strands against what the ramp predicts. Inner radii are drawn by inverting
// C(r) = ∫₀ʳ ρ(s)·2s ds / C(1), so r has the density p(r) = ρ(r)·2r / C(1) on [0, 1]; the expected count of inner
// strands in a band [r₀, r₁) is N_inner·(C(r₁) − C(r₀)). C is tabulated exactly as the core does (ramp.cpp:
// Simpson steps, negative ρ as 0, ρ ≡ 0 falls back to uniform), with rampModel's evaluation of ρ.
// Pure data plus one draw function over a 2D canvas context.
import type { RampParams, StrandBuffers } from '../../core/session';
import { evaluate, fromParams, type Ramp } from '../panel/rampModel';

/** Strand index range [start, end) of `tube` in merged buffers (a tube's strands are contiguous), or null. */
export function tubeStrandRange(tube: Uint32Array, id: number): [number, number] | null {
  const start = tube.indexOf(id);
  if (start < 0) return null;
  let end = start;
  while (end < tube.length && tube[end] === id) end++;
  return [start, end];
}

/** ρ(r) as the sampler sees it: the ramp's value, negative or non-finite as 0. */
function rhoAt(ramp: Ramp, r: number): number {
  const v = evaluate(ramp, r);
  return v > 0 && Number.isFinite(v) ? v : 0;
}

/** The core's C(r) table at r_i = i / samples (RadialSampler), and C(r) interpolated linearly in r² between nodes. */
export class RadialCdf {
  readonly table: Float64Array;
  /** C(1) before normalization (∫₀¹ ρ(s)·2s ds); 0 when the ramp is ≡ 0 and the uniform fallback applies. */
  readonly total: number;

  constructor(readonly ramp: Ramp, samples = 1024) {
    const m = Math.max(1, Math.floor(samples));
    const table = new Float64Array(m + 1);
    const f = (r: number): number => rhoAt(ramp, r) * 2 * r;
    let prev = f(0);
    for (let i = 1; i <= m; i++) {
      const cur = f(i / m), mid = f((i - 0.5) / m);
      table[i] = table[i - 1] + (prev + 4 * mid + cur) / (6 * m);
      prev = cur;
    }
    const total = table[m];
    if (!(total > 0) || !Number.isFinite(total)) {
      for (let i = 0; i <= m; i++) table[i] = (i / m) ** 2;
      this.total = 0;
    } else {
      for (let i = 0; i <= m; i++) table[i] /= total;
      this.total = total;
    }
    table[m] = 1;
    this.table = table;
  }

  cdf(r: number): number {
    const m = this.table.length - 1;
    if (!(r > 0)) return 0;
    if (r >= 1) return 1;
    const i = Math.min(Math.floor(r * m), m - 1);
    const ra = i / m, rb = (i + 1) / m;
    const w = (r * r - ra * ra) / (rb * rb - ra * ra);
    return this.table[i] + w * (this.table[i + 1] - this.table[i]);
  }

  /** p(r) = ρ(r)·2r / C(1): the density of an inner strand's radius (2r for the uniform fallback). */
  pdf(r: number): number {
    if (!(r >= 0 && r <= 1)) return 0;
    return this.total > 0 ? (rhoAt(this.ramp, r) * 2 * r) / this.total : 2 * r;
  }
}

export interface CrossSectionData {
  tube: number;
  /** Per strand of the tube: x, y in the unit disc. */
  points: Float32Array;
  /** Per strand: 1 for an outer strand (flags bit 0). */
  outer: Uint8Array;
  strands: number;
  outerCount: number;
  /** Equal bands of r over [0, 1] (r = 1 in the last): every strand, and the outer ones among them. */
  bins: { counts: Uint32Array; outer: Uint32Array };
  /** Per band: the inner strands the ramp predicts, N_inner·(C(r₁) − C(r₀)). */
  expected: Float64Array;
  /** The ramp drawn beside the disc: r, ρ(r), and p(r) (integrates to 1 over [0, 1]). */
  curve: { r: Float64Array; rho: Float64Array; pdf: Float64Array };
}

const OUTER = 1;

export function crossSectionData(
  buffers: Pick<StrandBuffers, 'tube' | 'r' | 'theta' | 'flags'>, tube: number, density: RampParams, bins = 10, curveSamples = 128,
): CrossSectionData | null {
  const range = tubeStrandRange(buffers.tube, tube);
  if (!range) return null;
  const [start, end] = range;
  const n = end - start;
  const points = new Float32Array(2 * n);
  const outer = new Uint8Array(n);
  const nb = Math.max(1, Math.floor(bins));
  const counts = new Uint32Array(nb);
  const outerBins = new Uint32Array(nb);
  let outerCount = 0;
  for (let i = 0; i < n; i++) {
    const s = start + i;
    const r = Math.min(1, Math.max(0, Number.isFinite(buffers.r[s]) ? buffers.r[s] : 0));
    const theta = buffers.theta[s];
    points[2 * i] = r * Math.cos(theta);
    points[2 * i + 1] = r * Math.sin(theta);
    const isOuter = (buffers.flags[s] & OUTER) !== 0;
    outer[i] = isOuter ? 1 : 0;
    const b = Math.min(nb - 1, Math.floor(r * nb));
    counts[b]++;
    if (isOuter) { outerBins[b]++; outerCount++; }
  }
  const cdf = new RadialCdf(fromParams(density));
  const inner = n - outerCount;
  const expected = new Float64Array(nb);
  for (let b = 0; b < nb; b++) expected[b] = inner * (cdf.cdf((b + 1) / nb) - cdf.cdf(b / nb));
  const m = Math.max(2, Math.floor(curveSamples));
  const curve = { r: new Float64Array(m + 1), rho: new Float64Array(m + 1), pdf: new Float64Array(m + 1) };
  for (let i = 0; i <= m; i++) {
    const r = i / m;
    curve.r[i] = r;
    curve.rho[i] = rhoAt(cdf.ramp, r);
    curve.pdf[i] = cdf.pdf(r);
  }
  return { tube, points, outer, strands: n, outerCount, bins: { counts, outer: outerBins }, expected, curve };
}

// --- drawing ---------------------------------------------------------------------------------------------------------

export const PLOT_COLORS = {
  background: '#1f2126', axis: '#4a505b', text: '#8b919c',
  inner: '#d9a066', outer: '#4fb3ff', ramp: '#e0aa6e', expected: '#7ee0a0',
};

/** Disc on the left (square), ramp ρ(r) top right, histogram with the expected counts bottom right. */
export function drawCrossSection(ctx: CanvasRenderingContext2D, data: CrossSectionData, width: number, height: number): void {
  const c = PLOT_COLORS;
  ctx.save();
  ctx.fillStyle = c.background;
  ctx.fillRect(0, 0, width, height);
  ctx.font = '10px system-ui, sans-serif';
  const pad = 6;
  // Disc.
  const size = Math.min(height - 2 * pad, width * 0.5 - 2 * pad);
  const cx = pad + size / 2, cy = height / 2, R = size / 2 - 2;
  ctx.strokeStyle = c.axis;
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.arc(cx, cy, R, 0, 2 * Math.PI);
  ctx.moveTo(cx - R, cy); ctx.lineTo(cx + R, cy);
  ctx.moveTo(cx, cy - R); ctx.lineTo(cx, cy + R);
  ctx.stroke();
  const dot = data.strands > 3000 ? 1 : data.strands > 800 ? 1.5 : 2;
  for (const wantOuter of [0, 1]) {
    ctx.fillStyle = wantOuter ? c.outer : c.inner;
    const d = wantOuter ? dot + 1.5 : dot;
    for (let i = 0; i < data.strands; i++) {
      if (data.outer[i] !== wantOuter) continue;
      ctx.fillRect(cx + data.points[2 * i] * R - d / 2, cy - data.points[2 * i + 1] * R - d / 2, d, d);
    }
  }
  // Right column: two panels over r ∈ [0, 1].
  const x0 = pad * 2 + size + 4, x1 = width - pad;
  const half = (height - 3 * pad) / 2;
  const px = (r: number): number => x0 + r * (x1 - x0);
  // ρ(r).
  const rampTop = pad, rampBottom = pad + half;
  const rhoMax = Math.max(1e-9, ...data.curve.rho);
  ctx.strokeStyle = c.axis;
  ctx.strokeRect(x0, rampTop, x1 - x0, half);
  ctx.strokeStyle = c.ramp;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  data.curve.r.forEach((r, i) => {
    const y = rampBottom - (data.curve.rho[i] / rhoMax) * (half - 4);
    if (i === 0) ctx.moveTo(px(r), y); else ctx.lineTo(px(r), y);
  });
  ctx.stroke();
  ctx.fillStyle = c.text;
  ctx.fillText('ρ(r)', x0 + 3, rampTop + 10);
  // Histogram: inner part, outer part stacked on top, expected inner counts as a curve through the band centres.
  const histTop = rampBottom + pad, histBottom = histTop + half;
  const nb = data.bins.counts.length;
  const maxCount = Math.max(1, ...data.bins.counts, ...data.expected);
  const py = (count: number): number => histBottom - (count / maxCount) * (half - 4);
  ctx.strokeStyle = c.axis;
  ctx.lineWidth = 1;
  ctx.strokeRect(x0, histTop, x1 - x0, half);
  for (let b = 0; b < nb; b++) {
    const left = px(b / nb) + 0.5, w = (x1 - x0) / nb - 1;
    const inner = data.bins.counts[b] - data.bins.outer[b];
    ctx.fillStyle = c.inner;
    ctx.fillRect(left, py(inner), w, histBottom - py(inner));
    if (data.bins.outer[b] > 0) {
      ctx.fillStyle = c.outer;
      ctx.fillRect(left, py(data.bins.counts[b]), w, py(inner) - py(data.bins.counts[b]));
    }
  }
  ctx.strokeStyle = c.expected;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  for (let b = 0; b < nb; b++) {
    const x = px((b + 0.5) / nb), y = py(data.expected[b]);
    if (b === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  }
  ctx.stroke();
  ctx.fillStyle = c.text;
  ctx.fillText('strands per band of r', x0 + 3, histTop + 10);
  ctx.restore();
}
