// The partial hair shown while a groom streams in (web/app/state/buffers.ts, StreamedHair): appended tube by tube
// into buffers that grow by doubling, it always equals the concatenation of the tubes so far, in arrival order.
import { describe, expect, it } from 'vitest';
import { StreamedHair } from '../../web/app/state/buffers';
import type { StrandBuffers } from '../../web/core/session';
import { concatBuffers, STRAND_BUFFER_NAMES } from '../../web/core/strandBuffers';

function tubeHair(tube: number, S: number, points: number, firstOffset = 0): StrandBuffers {
  const P = S * points;
  const f = (n: number, k: number) => new Float32Array(n).map((_, i) => tube * 1000 + k * 100 + i);
  return {
    positions: f(P * 3, 1),
    offsets: Uint32Array.from({ length: S + 1 }, (_, i) => firstOffset + i * points),
    tube: new Uint32Array(S).fill(tube), r: f(S, 2), theta: f(S, 3), flags: new Uint32Array(S).fill(tube % 2),
    rootUV: f(2 * S, 4), color: f(3 * S, 5), clump: new Uint32Array(S).fill(tube), t: f(P, 6), width: f(P, 7),
  };
}

describe('StreamedHair', () => {
  it('equals the concatenation of the tubes appended so far, across growth, and clears', () => {
    const hair = new StreamedHair();
    expect([...hair.view().offsets]).toEqual([0]);
    const parts: StrandBuffers[] = [];
    // Uneven tubes, one with offsets that start above 0 (a slice of a larger groom).
    for (const [tube, S, points, first] of [[5, 3, 4, 0], [2, 1, 7, 0], [9, 40, 3, 12], [0, 0, 5, 0], [7, 2, 2, 0]]) {
      const part = tubeHair(tube, S, points, first);
      parts.push(part);
      hair.append(part);
      const expected = concatBuffers(parts);
      const view = hair.view();
      for (const name of STRAND_BUFFER_NAMES) expect([...view[name]], name).toEqual([...expected[name]]);
    }
    expect(hair.points).toBe(3 * 4 + 7 + 40 * 3 + 4);
    hair.clear();
    expect(hair.points).toBe(0);
    expect(hair.view().positions.length).toBe(0);
  });

  it('an earlier view stays intact while more tubes are appended', () => {
    const hair = new StreamedHair();
    hair.append(tubeHair(1, 2, 3));
    const early = hair.view();
    const copy = early.positions.slice();
    for (let t = 2; t < 20; t++) hair.append(tubeHair(t, 5, 6));
    expect([...early.positions]).toEqual([...copy]);
    expect(early.offsets.length).toBe(3);
  });
});
