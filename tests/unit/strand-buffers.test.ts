// The strand buffer table (web/core/strandBuffers.ts) and the one concatenation built on it: every buffer keeps
// the core's element type (wasm/bindings/hairtubes.d.ts) and its exact values, offsets are rebased.
import { describe, expect, it } from 'vitest';
import { concatBuffers } from '../../web/core/strandBuffers';
import type { StrandBuffers } from '../../web/core/session';

/** S strands of `points` points each; every value distinct, clump ids above 2^24 (not exact in a float32). */
function part(seed: number, S: number, points: number): StrandBuffers {
  const P = S * points;
  const f = (n: number, k: number) => Float32Array.from({ length: n }, (_, i) => seed * 1000 + k * 100 + i + 0.25);
  const u = (n: number, k: number) => Uint32Array.from({ length: n }, (_, i) => seed * 1000 + k * 100 + i);
  return {
    positions: f(3 * P, 0),
    offsets: Uint32Array.from({ length: S + 1 }, (_, i) => i * points),
    tube: u(S, 1), r: f(S, 2), theta: f(S, 3), flags: u(S, 4), rootUV: f(2 * S, 5), color: f(3 * S, 6),
    clump: Uint32Array.from({ length: S }, (_, i) => 2 ** 24 + 1 + 2 * i + seed * 16),
    t: f(P, 7), width: f(P, 8),
  };
}

describe('concatBuffers', () => {
  it('keeps every buffer\'s element type and values (clump ids above 2^24 survive)', () => {
    const a = part(1, 2, 3), b = part(2, 3, 2);
    const merged = concatBuffers([a, b]);
    for (const name of Object.keys(a) as Array<keyof StrandBuffers>) {
      expect(merged[name].constructor, name).toBe(a[name].constructor);
      if (name === 'offsets') continue;
      expect([...merged[name]], name).toEqual([...a[name], ...b[name]]);
    }
    expect([...merged.clump]).toEqual([2 ** 24 + 17, 2 ** 24 + 19, 2 ** 24 + 33, 2 ** 24 + 35, 2 ** 24 + 37]);
    expect([...merged.offsets]).toEqual([0, 3, 6, 8, 10, 12]);
  });
});
