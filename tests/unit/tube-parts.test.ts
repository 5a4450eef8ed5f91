// Huge tubes split over workers (web/core/tubeParts.ts): how many parts a tube gets and where they go, and that a
// tube's parts (CoreSession.run with RunOptions.part, the wasm core's pointSpanWindow) joined in order are the whole
// tube's result byte for byte — a plain tube, a branching piece (a strand set per tip path), a ring tube (loops), a
// card and a fractured tube, with the style off and on (clumps, frizz, strays that change length).
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import type { TubeResult } from '../../web/core/groomService';
import { boxOf } from '../../web/core/positionsBox';
import { CoreSession, partStrands, type HairtubesCore, type StrandBuffers } from '../../web/core/session';
import { STRAND_BUFFER_NAMES } from '../../web/core/strandBuffers';
import { joinParts, partCounts, splitTubes } from '../../web/core/tubeParts';
import { splitByCost } from '../../web/core/pool';
import { STRAND_STRAY } from '../../web/io/strandData';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = process.env.HAIRTUBES_FIXTURES_DIR ?? here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));

const bytesOf = (a: Float32Array | Uint32Array) => Buffer.from(a.buffer, a.byteOffset, a.byteLength);
export function expectSameBuffers(got: StrandBuffers, want: StrandBuffers, label: string): void {
  for (const name of STRAND_BUFFER_NAMES) {
    expect(got[name].length, `${label}: ${name} length`).toBe(want[name].length);
    expect(bytesOf(got[name]).equals(bytesOf(want[name])), `${label}: ${name}`).toBe(true);
  }
}

describe('part counts and shares', () => {
  it('splits a tube into ⌊workers × its share of the strands⌋ parts, at most one per minPartStrands hairs', () => {
    expect(partCounts([100], 20000, 4, 4096)).toEqual([4]);
    expect(partCounts([100], 20000, 1, 4096)).toEqual([1]);  // one worker: nothing to share
    expect(partCounts([100], 9000, 4, 4096)).toEqual([2]);   // hairs allow two parts of ≥ 4096
    expect(partCounts([100], 4000, 4, 4096)).toEqual([1]);
    expect(partCounts([50, 50], 20000, 4, 4096)).toEqual([2, 2]);
    expect(partCounts([50, 50], 20000, 5, 4096)).toEqual([2, 2]);
    expect(partCounts([30, 30, 30], 20000, 4, 4096)).toEqual([1, 1, 1]);  // fewer workers than two a tube
    expect(partCounts([600, 100, 100, 100, 100], 20000, 4, 4096)).toEqual([2, 1, 1, 1, 1]);  // strands of unequal tubes
    expect(partCounts(new Array(100).fill(10), 20000, 4, 4096)).toEqual(new Array(100).fill(1));
    expect(partCounts([0, 0], 20000, 4, 4096)).toEqual([1, 1]);
    // Each worker of a split tube holds its points whole: no more copies than MAX_SPLIT_POINTS (32 Mi) hold.
    expect(partCounts([200000 * 32], 200000, 4, 4096)).toEqual([4]);   // 4 × 6.4 M points
    expect(partCounts([200000 * 63], 200000, 4, 4096)).toEqual([2]);   // upsample 2: 12.6 M points a copy
    expect(partCounts([200000 * 125], 200000, 4, 4096)).toEqual([1]);  // upsample 4: 25 M points, not split
  });

  it('keeps every whole tube where the base split put it and gives the other parts to the least loaded workers', () => {
    const costs = [600, 100, 100, 100, 100];
    const base = splitByCost(costs, 4);
    expect(base).toEqual([[0], [1, 4], [2], [3]]);
    const { shares, parts } = splitTubes(base, costs, [2, 1, 1, 1, 1]);
    // Tube 0's part 0 stays on worker 0; its part 1 goes to the least loaded other worker (2: 100, ties → lower).
    expect(shares).toEqual([[0], [1, 4], [0, 2], [3]]);
    expect(parts).toEqual([{ 0: { index: 0, of: 2 } }, {}, { 0: { index: 1, of: 2 } }, {}]);
    // No split: the base shares as they are.
    expect(splitTubes(base, costs, [1, 1, 1, 1, 1])).toEqual({ shares: base, parts: [{}, {}, {}, {}] });
    // More parts asked than there are workers: one a worker (every part has a worker to groom it).
    expect(splitTubes([[0], []], [10], [5])).toEqual({
      shares: [[0], [0]], parts: [{ 0: { index: 0, of: 2 } }, { 0: { index: 1, of: 2 } }],
    });
    // One tube over three workers: a part on each.
    expect(splitTubes([[0], [], []], [10], [3])).toEqual({
      shares: [[0], [0], [0]], parts: [{ 0: { index: 0, of: 3 } }, { 0: { index: 1, of: 3 } }, { 0: { index: 2, of: 3 } }],
    });
  });

  it('partStrands cuts S strands into runs that cover them once, in order', () => {
    for (const [S, of] of [[10, 3], [7, 7], [3, 4], [0, 2], [200001, 4]]) {
      let next = 0;
      for (let index = 0; index < of; index++) {
        const { first, count } = partStrands(S, index, of);
        expect(first).toBe(next);
        expect(count).toBeGreaterThanOrEqual(Math.floor(S / of));
        expect(count).toBeLessThanOrEqual(Math.ceil(S / of));
        next = first + count;
      }
      expect(next).toBe(S);
    }
  });
});

describe('a tube\'s parts joined are the whole tube', () => {
  let core: HairtubesCore;
  beforeAll(async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    core = await loadCoreNode();
  });

  const cases = [
    { file: 'tube_bent_tapered.obj', tube: 0 },
    { file: 'branching.obj', tube: 0 },
    { file: 'torus.obj', tube: 0 },
    { file: 'card.obj', tube: 0 },
  ];

  for (const { file, tube } of cases) {
    it(`${file}: parts of 1, 2, 3 and 7, style off, styled and fractured`, () => {
      const s = new CoreSession(core);
      s.loadMesh(fixture(file), 'obj');
      const d = s.params();
      const looks = [
        { hairsPerTube: 503, seed: 3 },
        { hairsPerTube: 503, seed: 3, clump: { ...d.clump, count: 6, strength: 0.7 }, frizz: { ...d.frizz, amplitude: 0.3 }, strays: { ...d.strays, percent: 9, length: 0.5 } },
        { hairsPerTube: 503, seed: 3, frizz: { ...d.frizz, amplitude: 0.2 }, strays: { ...d.strays, percent: 5 }, fracture: { ...d.fracture, enabled: true, cells: 4 } },
      ];
      for (const [k, look] of looks.entries()) {
        s.setParams({ ...d, ...look });
        s.setActiveTubes([tube]);
        const whole = s.run({ debug: false, checksum: false });
        const stats = whole.stats.tubes.find((t) => t.id === tube)!;
        expect(stats.status, `${file} look ${k}`).toBe('ok');
        const strays = [...whole.buffers.flags].filter((f) => f & STRAND_STRAY).length;
        expect(stats.strays).toBe(strays);
        if (k === 1) expect(strays).toBeGreaterThan(0);
        for (const of of [1, 2, 3, 7]) {
          const parts: TubeResult[] = [];
          for (let index = 0; index < of; index++) {
            const run = s.run({ debug: false, checksum: false, part: { index, of } });
            const partStats = run.stats.tubes.find((t) => t.id === tube)!;
            const { count } = partStrands(stats.strands, index, of);
            expect(partStats.strands).toBe(count);
            expect(run.stats.totals.strands).toBe(count);
            expect(partStats.points).toBe(run.buffers.t.length);
            expect(run.positionsBox).toEqual(boxOf(run.buffers.positions));
            parts.push({ tube, stats: partStats, buffers: run.buffers, positionsBox: run.positionsBox });
          }
          const joined = joinParts(tube, parts);
          const label = `${file} look ${k} in ${of}`;
          expectSameBuffers(joined.buffers!, whole.buffers, label);
          expect(joined.stats.strands).toBe(stats.strands);
          expect(joined.stats.points).toBe(stats.points);
          expect(joined.stats.strays, label).toBe(stats.strays);
          expect(joined.positionsBox).toEqual(boxOf(whole.buffers.positions));
        }
        // And the whole run after the parts is still the whole run (the scratch held a part).
        const again = s.run({ debug: false, checksum: false });
        expectSameBuffers(again.buffers, whole.buffers, `${file} look ${k} again`);
      }
      s.dispose();
    }, 60000);
  }

  it('a part leaves out what it is asked to, and its times patch is its strays\' t and width, counted from its first strand', () => {
    const s = new CoreSession(core);
    s.loadMesh(fixture('tube_bent_tapered.obj'), 'obj');
    const d = s.params();
    s.setParams({ hairsPerTube: 400, frizz: { ...d.frizz, amplitude: 0.2 }, strays: { ...d.strays, percent: 10, length: 0.6 } });
    s.setActiveTubes([0]);
    const whole = s.run({ debug: false, checksum: false });
    const { first, count } = partStrands(400, 1, 3);
    let handed: Uint32Array | null = null;
    const run = s.run({
      debug: false, checksum: false, part: { index: 1, of: 3 },
      leaveOut: () => ['offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width'],
      patchTimes: (flags) => {
        handed = flags.slice();
        const strays = [...flags.keys()].filter((k) => flags[k] & STRAND_STRAY);
        return new Uint32Array(strays);
      },
    });
    expect([...handed!]).toEqual([...whole.buffers.flags.slice(first, first + count)]);
    for (const name of ['offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width'] as const) expect(run.buffers[name].length, name).toBe(0);
    const P = whole.buffers.offsets[1];
    expect(bytesOf(run.buffers.positions).equals(bytesOf(whole.buffers.positions.subarray(first * P * 3, (first + count) * P * 3)))).toBe(true);
    expect([...run.buffers.flags]).toEqual([...whole.buffers.flags.slice(first, first + count)]);
    const patch = run.timesPatch!;
    expect(patch.strands.length).toBeGreaterThan(0);
    let at = 0;
    for (const local of patch.strands) {
      const from = whole.buffers.offsets[first + local];
      const n = whole.buffers.offsets[first + local + 1] - from;
      expect(bytesOf(patch.t.subarray(at, at + n)).equals(bytesOf(whole.buffers.t.subarray(from, from + n)))).toBe(true);
      expect(bytesOf(patch.width.subarray(at, at + n)).equals(bytesOf(whole.buffers.width.subarray(from, from + n)))).toBe(true);
      at += n;
    }
    expect(at).toBe(patch.t.length);
    s.dispose();
  });

  it('a part that does not exist, or a part of more than one tube, is refused by name and the session still grooms', () => {
    const s = new CoreSession(core);
    s.loadMesh(fixture('many_tubes.obj'), 'obj');
    s.setParams({ hairsPerTube: 50 });
    expect(() => s.run({ part: { index: 0, of: 2 } })).toThrow(/exactly one active tube/);
    s.setActiveTubes([1]);
    expect(() => s.run({ debug: false, part: { index: 2, of: 2 } })).toThrow(/part 2 of 2 does not exist/);
    expect(() => s.run({ debug: false, part: { index: 0, of: 0 } })).toThrow(/does not exist/);
    expect(() => s.run({ debug: false, deferStyle: true, part: { index: 0, of: 2 } })).toThrow(/without reuse/);
    expect(() => s.run({ part: { index: 0, of: 2 } })).toThrow(/without reuse/);  // debug layers default on
    expect(s.run({ debug: false, part: { index: 1, of: 2 } }).stats.totals.strands).toBe(25);
    s.dispose();
  });

  it('joinParts fails the tube with the status of a failed part', () => {
    const ok = { tube: 2, stats: { status: 'ok', strands: 1, points: 2, strays: 0, ms: { style: 1 } }, buffers: {} } as unknown as TubeResult;
    const bad = { tube: 2, stats: { status: 'resource-limit', message: 'tube 2: out of memory' } } as unknown as TubeResult;
    expect(joinParts(2, [ok, bad])).toEqual({ tube: 2, stats: bad.stats });
  });
});
