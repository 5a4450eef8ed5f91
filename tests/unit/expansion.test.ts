// Strands as data through the wasm core (docs/method.md §12c): each tube's packed description, read by
// web/core/expansion.ts and expanded by the reference expander (support/expandStrand.ts), gives the core's own
// strands; the worker handler sends the descriptions when a groom asks for them; damaged words are refused.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterEach, beforeAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, DEFERRED_STALE, STRAND_BUFFER_NAMES, type HairtubesCore } from '../../web/core/session';
import { Handler } from '../../web/core/handler';
import type { TubeResult } from '../../web/core/groomService';
import {
  EXPANSION_MAGIC, SOURCE_EXPLICIT, phaseTable, readExpansion, readTubeExpansions, type TubeExpansion,
} from '../../web/core/expansion';
import { expandStrand } from './support/expandStrand';

const fixture = (name: string) => new Uint8Array(readFileSync(fileURLToPath(new URL(`../../build/fixtures/${name}`, import.meta.url))));

interface Compared { points: number; strands: number; explicit: number; maxError: number; maxTError: number; diagonal: number }

/** Groom every tube of the session one at a time (as a worker does), expand its descriptions, compare. */
function compareTubes(s: CoreSession): Compared {
  const out: Compared = { points: 0, strands: 0, explicit: 0, maxError: 0, maxTError: 0, diagonal: 0 };
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const phases = phaseTable();
  for (let tube = 0; tube < s.tubeCount(); tube++) {
    s.setActiveTubes([tube]);
    const { buffers, stats } = s.run({ debug: false, checksum: false });
    const sets = readTubeExpansions(s.expansionWords(tube));
    if (stats.tubes.find((t) => t.id === tube)?.status !== 'ok') {
      expect(sets).toEqual([]);
      continue;
    }
    let at = 0;
    for (const e of sets) {
      const P = e.points;
      const pos = new Float32Array(P * 3);
      const t = new Float32Array(P);
      const w = new Float32Array(P);
      for (let strand = 0; strand < e.strands; strand++, at += P) {
        expandStrand(e, strand, phases, pos, t, w);
        if (e.recordInts[strand * 8 + 2] === SOURCE_EXPLICIT) out.explicit++;
        for (let k = 0; k < 3 * P; k++) {
          const want = buffers.positions[at * 3 + k];
          out.maxError = Math.max(out.maxError, Math.abs(pos[k] - want));
          lo[k % 3] = Math.min(lo[k % 3], want);
          hi[k % 3] = Math.max(hi[k % 3], want);
        }
        for (let i = 0; i < P; i++) out.maxTError = Math.max(out.maxTError, Math.abs(t[i] - buffers.t[at + i]));
      }
      out.strands += e.strands;
    }
    expect(at * 3).toBe(buffers.positions.length);  // the descriptions cover the tube's strands exactly
    out.points += at;
  }
  out.diagonal = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  return out;
}

describe('expansion descriptions from the wasm core', () => {
  let core: HairtubesCore;
  const sessions: CoreSession[] = [];
  const open = (file: string) => {
    const s = new CoreSession(core);
    sessions.push(s);
    s.loadMesh(fixture(file), 'auto');
    return s;
  };
  beforeAll(async () => {
    core = await loadCoreNode();
  });
  afterEach(() => {
    for (const s of sessions.splice(0)) s.dispose();
  });

  it('the sample groom with clump, frizz and strays expands to the core strands within 1e-5 of its size', () => {
    const s = open('sample_groom.obj');
    s.setParams({ hairsPerTube: 300, clump: { count: 9, strength: 0.7 } as never, frizz: { amplitude: 0.12 } as never, strays: { percent: 4 } as never });
    const c = compareTubes(s);
    expect(c.strands).toBe(60 * 300);
    expect(c.explicit).toBe(60 * 12);  // the strays (4 % of 300), nothing else
    expect(c.maxError).toBeLessThanOrEqual(1e-5 * c.diagonal);
    expect(c.maxTError).toBeLessThanOrEqual(2e-5);
  });

  it('rings, forks, cards and fracture expand too (a fractured tube per cell, a card as explicit strands)', () => {
    for (const file of ['torus_irregular.obj', 'fork_irregular.obj', 'card_irregular.obj', 'spikes.obj']) {
      const s = open(file);
      s.setParams({ hairsPerTube: 200, clump: { count: 5, strength: 0.5 } as never, frizz: { amplitude: 0.2 } as never, strays: { percent: 5, length: 0.4 } as never });
      const c = compareTubes(s);
      expect(c.strands, file).toBeGreaterThan(0);
      expect(c.maxError, file).toBeLessThanOrEqual(1e-5 * c.diagonal);
      if (file.startsWith('card')) expect(c.explicit, file).toBe(c.strands);
    }
    const f = open('tube_bent_tapered.obj');
    f.setParams({ hairsPerTube: 400, fracture: { enabled: true, cells: 5 } as never, frizz: { amplitude: 0.1 } as never });
    const c = compareTubes(f);
    expect(c.strands).toBe(400);
    expect(c.explicit).toBe(0);
    expect(c.maxError).toBeLessThanOrEqual(1e-5 * c.diagonal);
    {
      f.setActiveTubes([0]);
      f.run({ debug: false });
      const [e] = readTubeExpansions(f.expansionWords(0));
      expect(e.pieceCount).toBe(5);  // one blend per cell
    }
  });

  it('a description is a small share of the points it stands for', () => {
    const s = open('tube_bent_tapered.obj');
    s.setParams({ hairsPerTube: 4000, frizz: { amplitude: 0.1 } as never });
    const { buffers } = s.run({ debug: false });
    const words = s.expansionWords(0);
    const points = buffers.positions.byteLength + buffers.t.byteLength + buffers.width.byteLength;
    expect(words.byteLength * 10).toBeLessThan(points);
  });

  it('the handler sends each tube\'s description when the groom asks, and only then', async () => {
    const s = open('sample_groom.obj');
    const results: TubeResult[] = [];
    const handler = new Handler(s, (message) => {
      if (message.type === 'tube') results.push(message.result);
    }, { yieldToEventLoop: async () => {} });
    const params = { ...s.params(), hairsPerTube: 50 };
    await handler.handle({ type: 'groom', id: 1, jobId: 1, params, tubes: [3, 4], debug: false, expansion: true });
    expect(results.map((r) => r.tube)).toEqual([3, 4]);
    for (const r of results) {
      const sets = readTubeExpansions(r.expansion as Uint32Array);
      expect(sets.reduce((n, e) => n + e.strands * e.points, 0) * 3).toBe(r.buffers?.positions.length);
    }
    results.length = 0;
    await handler.handle({ type: 'groom', id: 2, jobId: 2, params, tubes: [3], debug: false });
    expect(results[0].expansion).toBeUndefined();
  });

  it('run({ deferStyle: true }) gives the same words, leaves the stale arrays out, and a full run after it is exact', () => {
    const sameBytes = (a: ArrayBufferView, b: ArrayBufferView) =>
      a.byteLength === b.byteLength &&
      Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength));
    for (const [file, hairs] of [['sample_groom.obj', 300], ['fork_irregular.obj', 200], ['card_irregular.obj', 200]] as const) {
      const params = {
        hairsPerTube: hairs, clump: { count: 9, strength: 0.7 } as never, frizz: { amplitude: 0.12 } as never,
        strays: { percent: 4, length: 0.3 } as never, fracture: { enabled: file === 'sample_groom.obj', cells: 3 } as never,
      };
      const full = open(file);
      full.setParams(params);
      const fullRun = full.run({ debug: false });
      const tubes = [...Array(full.tubeCount()).keys()];
      const words = tubes.map((t) => full.expansionWords(t));
      expect(words.some((w) => w.length > 0), file).toBe(true);

      const s = open(file);
      s.setParams(params);
      const deferred = s.run({ debug: false, deferStyle: true });
      expect(deferred.stats.checksum, file).toBe('');
      for (const name of DEFERRED_STALE) expect(deferred.buffers[name], `${file}: ${name} left out`).toHaveLength(0);
      for (const name of ['flags', 'clump'] as const)
        expect(sameBytes(deferred.buffers[name], fullRun.buffers[name]), `${file}: ${name}`).toBe(true);
      for (const t of tubes) expect(sameBytes(s.expansionWords(t), words[t]), `${file}: tube ${t}`).toBe(true);

      // The next full run copies every stale array again (none was held) and is exact, array by array.
      const after = s.run({ debug: false, reuse: deferred.buffers });
      for (const name of STRAND_BUFFER_NAMES)
        expect(sameBytes(after.buffers[name], fullRun.buffers[name]), `${file}: ${name} after`).toBe(true);
      expect(after.stats.checksum, file).toBe(fullRun.stats.checksum);
      expect(after.stats.checksum, file).toMatch(/^fnv1a32:/);
      for (const t of tubes) expect(sameBytes(s.expansionWords(t), words[t]), `${file}: tube ${t} after`).toBe(true);
      // A full run of the same params keeps what did not move (every array: the same objects).
      const again = s.run({ debug: false, reuse: after.buffers });
      for (const name of STRAND_BUFFER_NAMES) expect(again.buffers[name], `${file}: ${name} reused`).toBe(after.buffers[name]);
    }
  });

  it('deferred restyles one tube at a time, as a worker runs them, describe what a fresh session does, and the full runs after them are exact', () => {
    const s = open('sample_groom.obj');
    s.setParams({ hairsPerTube: 200, clump: { count: 6, strength: 0.5 } as never, strays: { percent: 3 } as never });
    for (const tube of [0, 1, 2]) {
      s.setActiveTubes([tube]);
      s.run({ debug: false, checksum: false });
    }
    const patches = [
      { frizz: { amplitude: 0.2 } }, { clump: { count: 11, strength: 0.8 } }, { clump: { count: 6 } },
      { clump: { strength: 0.3 } }, { frizz: { amplitude: 0.05 } }, { strays: { percent: 7, length: -0.3 } },
      { strays: { percent: 4 } }, { seed: 9 }, { hairsPerTube: 150 }, { frizz: { amplitude: 0.3 } },
    ];
    for (const patch of patches) {
      s.setParams(patch as never);
      const fresh = open('sample_groom.obj');
      fresh.setParams(s.params());
      const want = [0, 1, 2].map((tube) => {
        fresh.setActiveTubes([tube]);
        return { run: fresh.run({ debug: false }), words: fresh.expansionWords(tube) };
      });
      // The preview: every tube deferred, its words and labels only.
      for (const tube of [0, 1, 2]) {
        s.setActiveTubes([tube]);
        const got = s.run({ debug: false, deferStyle: true });
        for (const name of DEFERRED_STALE) expect(got.buffers[name], `${JSON.stringify(patch)}: ${name}`).toHaveLength(0);
        expect(got.buffers.flags).toEqual(want[tube].run.buffers.flags);
        expect(got.buffers.clump).toEqual(want[tube].run.buffers.clump);
        expect(s.expansionWords(tube)).toEqual(want[tube].words);
      }
      // Then the exact groom of every tube: every array as the fresh session's.
      for (const tube of [0, 1, 2]) {
        s.setActiveTubes([tube]);
        const got = s.run({ debug: false });
        for (const name of STRAND_BUFFER_NAMES)
          expect(got.buffers[name], `${JSON.stringify(patch)}: tube ${tube} ${name}`).toEqual(want[tube].run.buffers[name]);
        expect(got.stats.checksum).toBe(want[tube].run.stats.checksum);
        expect(s.expansionWords(tube)).toEqual(want[tube].words);
      }
    }
  });

  it('damaged words are refused with a reason', () => {
    const s = open('tube_bent_tapered.obj');
    s.setParams({ hairsPerTube: 100 });
    s.run({ debug: false });
    const words = s.expansionWords(0);
    const sets = readTubeExpansions(words);
    expect(sets).toHaveLength(1);
    const one = words.subarray(2, 2 + words[1]);
    expect(one[0]).toBe(EXPANSION_MAGIC);
    expect(() => readExpansion(one.subarray(0, one.length - 1))).toThrow(/expansion:/);
    const bad = one.slice();
    bad[0] = 0;
    expect(() => readExpansion(bad)).toThrow(/not a packed description/);
    expect(() => readTubeExpansions(words.subarray(0, words.length - 3))).toThrow(/runs past the end/);
    const e: TubeExpansion = sets[0];
    expect(e.records.length).toBe(100 * 8);
    expect(() => s.expansionWords(-1)).toThrow(/bad tube id/);
    expect(s.expansionWords(99)).toHaveLength(0);
  });
});
