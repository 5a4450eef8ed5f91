// Synthetic strand buffers for the exporter tests: given tube ids and point counts per strand, deterministic
// pseudo-random positions (magnitudes from 1e-7 to 1e3, both signs), tapering widths, t from 0 to 1, colours and
// root UVs — every value a float32 already, so exact comparisons after a round trip are meaningful.
import type { StrandBuffers } from '../../../web/core/session';

export type Strands = Omit<StrandBuffers, 'clump'> & { clump?: Uint32Array };

/** mulberry32: small, seeded, good enough for test data. */
export function random(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export interface StrandSpec {
  tube: number;
  points: number;
}

export function makeStrands(specs: StrandSpec[], options: { seed?: number; clump?: boolean; white?: boolean } = {}): Strands {
  const rnd = random(options.seed ?? 7);
  const S = specs.length;
  const P = specs.reduce((n, s) => n + s.points, 0);
  const offsets = new Uint32Array(S + 1);
  specs.forEach((s, i) => (offsets[i + 1] = offsets[i] + s.points));
  const positions = new Float32Array(3 * P);
  const scales = [1e-7, 0.01, 1, 37.5, 1000];
  for (let i = 0; i < 3 * P; i++) positions[i] = (rnd() * 2 - 1) * scales[Math.floor(rnd() * scales.length)];
  const t = new Float32Array(P);
  const width = new Float32Array(P);
  for (let s = 0; s < S; s++) {
    const n = specs[s].points;
    const root = 0.005 + 0.01 * rnd();
    for (let k = 0; k < n; k++) {
      const p = offsets[s] + k;
      t[p] = n > 1 ? k / (n - 1) : 0;
      width[p] = root * (1 - 0.8 * t[p]);
    }
  }
  const color = new Float32Array(3 * S);
  for (let i = 0; i < 3 * S; i++) color[i] = options.white ? 1 : rnd();
  const rootUV = new Float32Array(2 * S);
  for (let i = 0; i < 2 * S; i++) rootUV[i] = rnd();
  const buffers: Strands = {
    positions,
    offsets,
    tube: Uint32Array.from(specs, (s) => s.tube),
    r: Float32Array.from(specs, () => rnd()),
    theta: Float32Array.from(specs, () => rnd() * 6.28),
    flags: Uint32Array.from(specs, (_, i) => i % 3),
    rootUV,
    color,
    t,
    width,
  };
  if (options.clump) buffers.clump = Uint32Array.from(specs, (_, i) => i % 4);
  return buffers;
}

/** Several tubes with different strand point counts (ids not contiguous, one tube's strands interleaved). */
export function sampleSpecs(): StrandSpec[] {
  return [
    { tube: 3, points: 5 },
    { tube: 3, points: 5 },
    { tube: 3, points: 5 },
    { tube: 0, points: 2 },
    { tube: 0, points: 7 },
    { tube: 12, points: 4 },
    { tube: 0, points: 3 },
    { tube: 12, points: 4 },
  ];
}
