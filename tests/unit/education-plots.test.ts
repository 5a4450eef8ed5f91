// The two 2D plots of the education mode. Figure 5: a tube's strands in the cross-section disc, the radial
// histogram (every strand counted once), and the expected density ρ(r)·2r / C(1) (integrates to 1; its band
// expectations match the core's C(r) table). Figure 3: per-tube normalization of the geodesic distance and the
// (distance, field) scatter of one tube with its rank correlation.
import { describe, expect, it } from 'vitest';
import type { RampParams } from '../../web/core/session';
import { crossSectionData, RadialCdf, tubeStrandRange } from '../../web/app/education/crossSectionPlot';
import { fieldDistanceData, normalizePerTube, spearman } from '../../web/app/education/fieldDistancePlot';
import { createRamp } from '../../web/app/panel/rampModel';

const uniform: RampParams = { keys: [[0, 1], [1, 1]], interp: 'linear' };
const hollow: RampParams = { keys: [[0, 0], [0.6, 0.05], [0.85, 1], [1, 1]], interp: 'smooth' };

/** Simpson's rule over [0, 1] with m (even) steps. */
function integrate(f: (r: number) => number, m = 2000): number {
  let s = f(0) + f(1);
  for (let i = 1; i < m; i++) s += (i % 2 ? 4 : 2) * f(i / m);
  return s / (3 * m);
}

/** Tubes 3 and 5: `outer` strands at r = 1, then `inner` strands at r = √u (uniform in the disc), θ spread. */
function buffers(tubes: Array<{ id: number; outer: number; inner: number }>) {
  const tube: number[] = [], r: number[] = [], theta: number[] = [], flags: number[] = [];
  for (const t of tubes) {
    for (let j = 0; j < t.outer; j++) { tube.push(t.id); r.push(1); theta.push((2 * Math.PI * j) / t.outer); flags.push(1); }
    for (let i = 0; i < t.inner; i++) {
      tube.push(t.id); r.push(Math.sqrt((i + 0.5) / t.inner)); theta.push(i * 2.399963); flags.push(i % 7 === 0 ? 4 : 0);
    }
  }
  return { tube: new Uint32Array(tube), r: new Float32Array(r), theta: new Float32Array(theta), flags: new Uint32Array(flags) };
}

describe('Figure 5: cross-section', () => {
  const b = buffers([{ id: 3, outer: 24, inner: 976 }, { id: 5, outer: 16, inner: 200 }]);

  it('the tube\'s strands only: one point per strand at (r cos θ, r sin θ), outer ones on the unit circle', () => {
    expect(tubeStrandRange(b.tube, 5)).toEqual([1000, 1216]);
    expect(tubeStrandRange(b.tube, 4)).toBeNull();
    const d = crossSectionData(b, 5, uniform)!;
    expect(d.strands).toBe(216);
    expect(d.outerCount).toBe(16);
    expect(d.points.length).toBe(2 * 216);
    for (let i = 0; i < d.strands; i++) {
      const x = d.points[2 * i], y = d.points[2 * i + 1];
      const s = 1000 + i;
      expect(Math.hypot(x, y)).toBeCloseTo(b.r[s], 5);
      expect(x).toBeCloseTo(b.r[s] * Math.cos(b.theta[s]), 5);
      if (d.outer[i]) expect(Math.hypot(x, y)).toBeCloseTo(1, 5);
    }
    expect(crossSectionData(b, 9, uniform)).toBeNull();
  });

  it('histogram: bins sum to the strand count, the outer strands all in the last band', () => {
    const d = crossSectionData(b, 3, uniform, 10)!;
    expect(d.bins.counts.reduce((a, c) => a + c, 0)).toBe(1000);
    expect(d.bins.outer.reduce((a, c) => a + c, 0)).toBe(24);
    expect(d.bins.outer[9]).toBe(24);
    for (const bins of [1, 7, 32]) {
      const e = crossSectionData(b, 3, hollow, bins)!;
      expect(e.bins.counts.reduce((a, c) => a + c, 0), `${bins} bins`).toBe(1000);
    }
  });

  it('expected counts: N_inner·ΔC per band, summing to the inner count; a uniform scatter matches them', () => {
    const d = crossSectionData(b, 3, uniform, 10)!;
    expect(d.expected.reduce((a, c) => a + c, 0)).toBeCloseTo(976, 6);
    // Uniform in the disc: band k holds (2k + 1)/100 of the inner strands.
    for (let k = 0; k < 10; k++) expect(d.expected[k]).toBeCloseTo(976 * (2 * k + 1) / 100, 3);
    // The synthetic r = √((i + ½)/N) is that distribution exactly (± one strand at band edges).
    for (let k = 0; k < 10; k++) expect(Math.abs(d.bins.counts[k] - d.bins.outer[k] - d.expected[k])).toBeLessThanOrEqual(1);
  });

  it('the expected density ρ(r)·2r / C(1) integrates to 1, for linear, smooth and all-zero ramps', () => {
    for (const ramp of [uniform, hollow, { keys: [[0, 1], [0.5, 0.2], [1, 0.6]], interp: 'linear' } as RampParams, { keys: [[0, 0], [1, 0]], interp: 'linear' } as RampParams]) {
      const cdf = new RadialCdf(createRamp(ramp.keys, ramp.interp));
      expect(integrate((r) => cdf.pdf(r)), JSON.stringify(ramp.keys)).toBeCloseTo(1, 4);
      // And C is its integral (to the table's resolution).
      for (const r of [0.1, 0.37, 0.5, 0.83]) expect(cdf.cdf(r)).toBeCloseTo(integrate((s) => (s <= r ? cdf.pdf(s) : 0), 20000), 3);
    }
    const d = crossSectionData(b, 3, hollow, 10, 256)!;
    const m = d.curve.r.length - 1;
    let trapezoid = 0;
    for (let i = 0; i < m; i++) trapezoid += (d.curve.pdf[i] + d.curve.pdf[i + 1]) / (2 * m);
    expect(trapezoid).toBeCloseTo(1, 3);
    expect(d.curve.rho[0]).toBe(0);
    expect(d.curve.rho[m]).toBe(1);
  });

  it('C(r) is the core\'s table: r² for a constant ramp, uniform fallback for ρ ≡ 0', () => {
    const c = new RadialCdf(createRamp([[0, 0.5], [1, 0.5]]));
    for (const r of [0, 0.01, 0.3, 0.77, 1]) expect(c.cdf(r)).toBeCloseTo(r * r, 12);
    const zero = new RadialCdf(createRamp([[0, 0], [1, 0]]));
    expect(zero.total).toBe(0);
    expect(zero.cdf(0.5)).toBeCloseTo(0.25, 12);
    expect(zero.pdf(0.5)).toBeCloseTo(1, 12);
  });
});

describe('Figure 3: field against geodesic distance', () => {
  it('normalizes each tube to [0, 1] on its own, keeps NaN, a constant tube gives 0', () => {
    const values = new Float32Array([2, 4, 6, NaN, 10, 30, 20, 5, 5]);
    const tubes = new Uint32Array([0, 0, 0, 0, 1, 1, 1, 2, 2]);
    expect([...normalizePerTube(values, tubes)]).toEqual([0, 0.5, 1, NaN, 0, 1, 0.5, 0, 0]);
  });

  it('plots the tube\'s vertices with both values finite; monotone data has Spearman 1', () => {
    // Tube 1: field = distance² (monotone, not linear), one vertex without a geodesic.
    const tubes = new Uint32Array([0, 0, 1, 1, 1, 1, 1]);
    const geodesic = normalizePerTube(new Float32Array([0, 1, 0, 1, 2, NaN, 4]), tubes);
    const field = new Float32Array([0.5, 0.5, 0, 1 / 16, 0.25, 0.3, 1]);
    const d = fieldDistanceData(field, geodesic, tubes, 1)!;
    expect([...d.x]).toEqual([0, 0.25, 0.5, 1]);
    expect([...d.y]).toEqual([0, 1 / 16, 0.25, 1].map(Math.fround));
    expect(d.spearman).toBeCloseTo(1, 12);
    expect(fieldDistanceData(field, geodesic, tubes, 7)).toBeNull();
  });

  it('Spearman: −1 reversed, ties averaged, NaN for a constant series', () => {
    const x = Float64Array.from([1, 2, 3, 4, 5]);
    expect(spearman(x, Float64Array.from([5, 4, 3, 2, 1]))).toBeCloseTo(-1, 12);
    expect(spearman(x, Float64Array.from([1, 1, 2, 2, 3]))).toBeCloseTo(0.9486833, 6);
    expect(spearman(x, Float64Array.from([2, 2, 2, 2, 2]))).toBeNaN();
  });
});
