// Merging per-tube results (web/core/merge.ts): buffers concatenated in tube order with rebased offsets, totals
// summed, and — on the wasm core — the checksum of the merged per-tube runs equal to one run over all tubes, which
// is what the CLI prints for the same mesh and parameters.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { FNV1A32_START, fnv1a32, fnv1a32Update, positionsChecksum } from '../../web/core/checksum';
import type { TubeResult } from '../../web/core/groomService';
import { failedTubeStats, mergeTubeResults, mergeTubeResultsInSlices, sumCounters } from '../../web/core/merge';
import { concatBuffers, RECYCLE_LIMIT_BYTES, spareWithinLimit, timesPatchProblem } from '../../web/core/strandBuffers';
import { boxOf, emptyBox, isPositionsBox, joinBoxes, knownBox } from '../../web/core/positionsBox';
import { CoreSession, type GroomParamsPatch, type HairtubesCore, STRAND_BUFFER_NAMES, type StrandBuffers } from '../../web/core/session';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = process.env.HAIRTUBES_FIXTURES_DIR ?? here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));

function sameBytes(a: ArrayBufferView, b: ArrayBufferView): boolean {
  return Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength));
}

/** S strands of `points` points each, every value tagged with the tube id. */
function strands(tube: number, S: number, points: number): StrandBuffers {
  const P = S * points;
  const f = (n: number) => new Float32Array(n).fill(tube);
  return {
    positions: new Float32Array(P * 3).map((_, i) => tube * 1000 + i),
    offsets: Uint32Array.from({ length: S + 1 }, (_, i) => i * points),
    tube: new Uint32Array(S).fill(tube),
    r: f(S), theta: f(S), flags: new Uint32Array(S).fill(tube), rootUV: f(2 * S), color: f(3 * S), clump: new Uint32Array(S), t: f(P), width: f(P),
  };
}

function okResult(tube: number, S: number, points: number): TubeResult {
  const stats = failedTubeStats(tube, 'ok', '');
  return {
    tube,
    stats: { ...stats, status: 'ok', strands: S, points: S * points, ms: { operators: 1, field: 2, rings: 3, strands: 4, style: 0 } },
    buffers: strands(tube, S, points),
  };
}

describe('concatBuffers / mergeTubeResults', () => {
  it('rebases offsets and concatenates every buffer', () => {
    const merged = concatBuffers([strands(0, 2, 3), strands(1, 1, 5), strands(2, 0, 4)]);
    expect([...merged.offsets]).toEqual([0, 3, 6, 11]);
    expect([...merged.tube]).toEqual([0, 0, 1]);
    expect(merged.positions.length).toBe(11 * 3);
    expect(merged.t.length).toBe(11);
    expect(merged.rootUV.length).toBe(6);
    expect(merged.color.length).toBe(9);
    for (const name of STRAND_BUFFER_NAMES) expect(merged[name].buffer.byteLength).toBe(merged[name].byteLength);
    const empty = concatBuffers([]);
    expect([...empty.offsets]).toEqual([0]);
    expect(empty.positions.length).toBe(0);
  });

  it('writes a tube\'s times patch over its held t and width at its strands\' points, whatever is offered for reuse', () => {
    // Tube 1: 4 strands of 3, 2, 5, 1 points (offsets not from 0: a slice of a larger groom); strands 0 and 2 patched.
    const held = okResult(1, 4, 3);
    const b = held.buffers!;
    b.offsets = Uint32Array.of(7, 10, 12, 17, 18);
    b.positions = new Float32Array(11 * 3);
    b.t = Float32Array.from({ length: 11 }, (_, i) => i / 10);
    b.width = Float32Array.from({ length: 11 }, (_, i) => 1 + i);
    const patch = { strands: Uint32Array.of(0, 2), t: Float32Array.of(-1, -2, -3, -4, -5, -6, -7, -8), width: Float32Array.of(1e3, 1e3, 1e3, 2e3, 2e3, 2e3, 2e3, 2e3) };
    expect(timesPatchProblem(patch, b.offsets)).toBeNull();
    expect(timesPatchProblem({ ...patch, strands: Uint32Array.of(2, 0) }, b.offsets)).toMatch(/strand 0 of 4 out of order/);
    expect(timesPatchProblem({ ...patch, strands: Uint32Array.of(0, 4) }, b.offsets)).toMatch(/strand 4 of 4 out of order or range/);
    expect(timesPatchProblem({ ...patch, strands: Uint32Array.of(0, 1) }, b.offsets)).toMatch(/8 t and 8 widths for 5 points/);
    const first = okResult(0, 2, 4);
    const patched: TubeResult = { ...held, timesPatch: patch };
    const reuse = { t: new Float32Array(8 + 11).fill(9), width: new Float32Array(8 + 11).fill(9) };
    const { buffers } = mergeTubeResults([patched, first], { reuse });
    expect(buffers.t).not.toBe(reuse.t);
    expect([...buffers.t.subarray(8)].map((v) => Math.round(v * 10) / 10)).toEqual([-1, -2, -3, 0.3, 0.4, -4, -5, -6, -7, -8, 1]);
    expect([...buffers.width.subarray(8)]).toEqual([1e3, 1e3, 1e3, 4, 5, 2e3, 2e3, 2e3, 2e3, 2e3, 11]);
    expect([...buffers.t.subarray(0, 8)]).toEqual(new Array(8).fill(0));
    // Nothing patched: the reuse stands.
    expect(mergeTubeResults([held, first], { reuse }).buffers.t).toBe(reuse.t);
    // The held arrays themselves are left as they were.
    expect(b.t[0]).toBe(0);
  });

  it('orders by tube, skips failed tubes in the buffers, sums the totals, checksums the positions', () => {
    const results = [okResult(2, 3, 4), { tube: 1, stats: failedTubeStats(1, 'no-valid-field', 'tube 1: no field') }, okResult(0, 2, 4)];
    const { tubes, stats, buffers } = mergeTubeResults(results, { loadMs: 5, runMs: 50 });
    expect(tubes.map((t) => t.tube)).toEqual([0, 1, 2]);
    expect(stats.tubes.map((t) => t.status)).toEqual(['ok', 'no-valid-field', 'ok']);
    expect(stats.totals).toMatchObject({ tubes: 3, groomed: 2, failed: 1, strands: 5, points: 20 });
    expect(stats.totals.ms).toMatchObject({ load: 5, operators: 2, field: 4, rings: 6, strands: 8, run: 50 });
    expect([...buffers.tube]).toEqual([0, 0, 2, 2, 2]);
    expect(buffers.positions[0]).toBe(0);
    expect(buffers.positions[2 * 4 * 3]).toBe(2000);
    expect(stats.checksum).toBe(positionsChecksum(buffers.positions));
    expect(stats.warnings).toEqual([]);
  });

  it('in slices: the same buffers and checksum, with the event loop given a turn between slices', async () => {
    // 40 tubes of 1 MB of positions each: more than one hash step and one copy step per tube.
    const results = Array.from({ length: 40 }, (_, t) => okResult(39 - t, 200, 450));
    const whole = mergeTubeResults(results, { runMs: 1 });
    let turns = 0;
    const sliced = await mergeTubeResultsInSlices(results, { runMs: 1 }, { sliceMs: 0, yieldToEventLoop: async () => { turns++; } });
    expect(sliced.stats.checksum).toBe(whole.stats.checksum);
    expect(sliced.stats.totals).toEqual({ ...whole.stats.totals, ms: { ...whole.stats.totals.ms, buffers: sliced.stats.totals.ms.buffers } });
    for (const key of STRAND_BUFFER_NAMES) expect(sameBytes(sliced.buffers[key], whole.buffers[key]), key).toBe(true);
    // One turn after each tube's copy and each 1 MB of hashing (40 × 200 × 450 × 12 bytes = 41.2 MiB → 42 steps).
    expect(turns).toBe(40 + Math.ceil((40 * 200 * 450 * 12) / (1 << 20)));
  });

  it('reused arrays stand in for the concatenation, and a given positions hash for hashing them', () => {
    const results = Array.from({ length: 6 }, (_, t) => okResult(t, 30, 12));
    const whole = mergeTubeResults(results);
    const positions = whole.buffers.positions.slice();
    const t = whole.buffers.t.slice();
    const hash = fnv1a32(positions);
    const again = mergeTubeResults(results, { reuse: { positions, t }, positionsHash: hash });
    expect(again.buffers.positions).toBe(positions);
    expect(again.buffers.t).toBe(t);
    expect(again.stats.checksum).toBe(whole.stats.checksum);
    for (const key of STRAND_BUFFER_NAMES) expect(sameBytes(again.buffers[key], whole.buffers[key]), key).toBe(true);
    // An array of the wrong length is not used; a hash without reused positions is not trusted.
    const short = mergeTubeResults(results, { reuse: { t: t.subarray(1) }, positionsHash: 123 });
    expect(short.buffers.t).not.toBe(t);
    expect(short.stats.checksum).toBe(whole.stats.checksum);
  });

  it('spare arrays take the concatenation (their old values never show); too small or of another type, fresh ones', () => {
    const results = Array.from({ length: 5 }, (_, t) => okResult(t, 20, 9));
    const whole = mergeTubeResults(results);
    // Bigger than needed and full of another groom's values (offsets[0] too).
    const spare = {
      positions: new Float32Array(whole.buffers.positions.length + 300).fill(7),
      offsets: new Uint32Array(whole.buffers.offsets.length + 5).fill(9),
      t: new Float32Array(whole.buffers.t.length).fill(-1),
      width: new Uint32Array(whole.buffers.width.length) as unknown as Float32Array,  // another type
      r: new Float32Array(3),  // too small
    };
    const into = mergeTubeResults(results, { spare });
    expect(into.buffers.positions.buffer).toBe(spare.positions.buffer);
    expect(into.buffers.offsets.buffer).toBe(spare.offsets.buffer);
    expect(into.buffers.t.buffer).toBe(spare.t.buffer);
    expect(into.buffers.width.buffer).not.toBe(spare.width.buffer);
    expect(into.buffers.r.buffer).not.toBe(spare.r.buffer);
    expect(into.stats.checksum).toBe(whole.stats.checksum);
    for (const key of STRAND_BUFFER_NAMES) expect(sameBytes(into.buffers[key], whole.buffers[key]), key).toBe(true);
  });

  it('the spare a merge keeps: every array within the limit; over it, the positions, t and width first, then what fits', () => {
    const merged = mergeTubeResults(Array.from({ length: 3 }, (_, t) => okResult(t, 10, 8))).buffers;
    const bytes = (name: keyof StrandBuffers) => merged[name].buffer.byteLength;
    const all = STRAND_BUFFER_NAMES.reduce((n, name) => n + bytes(name), 0);
    expect(Object.keys(spareWithinLimit(merged)).sort()).toEqual([...STRAND_BUFFER_NAMES].sort());
    expect(all).toBeLessThan(RECYCLE_LIMIT_BYTES);
    // Room for exactly the positions, t and width: those three.
    const most = spareWithinLimit(merged, bytes('positions') + bytes('t') + bytes('width'));
    expect(Object.keys(most).sort()).toEqual(['positions', 't', 'width']);
    for (const name of ['positions', 't', 'width'] as const) expect(most[name]).toBe(merged[name]);
    // 30 strands of 8 points: t is 960 bytes. Room for the positions and 959 more: not t nor width, then the
    // per-strand arrays in buffer order while they fit (offsets 124, tube, r, theta, flags 120 each, rootUV 240:
    // 844; color 360 and clump 120 would pass 959).
    expect(bytes('t')).toBe(960);
    const some = spareWithinLimit(merged, bytes('positions') + 959);
    expect(Object.keys(some).sort()).toEqual(['flags', 'offsets', 'positions', 'r', 'rootUV', 'theta', 'tube']);
    expect(Object.keys(spareWithinLimit(merged, bytes('positions') - 1)).includes('positions')).toBe(false);
    // An array already handed on (its buffer transferred: length 0) is not kept.
    expect(spareWithinLimit({ ...merged, positions: new Float32Array(0) }).positions).toBeUndefined();
  });

  it('an FNV-1a over slices is the FNV-1a of the whole', () => {
    const data = new Float32Array(1000).map((_, i) => Math.sin(i) * 100);
    const bytes = new Uint8Array(data.buffer);
    let h = FNV1A32_START;
    for (let i = 0; i < bytes.length; i += 333) h = fnv1a32Update(h, bytes.subarray(i, i + 333));
    expect(h).toBe(fnv1a32(data));
    expect(fnv1a32(new Uint8Array(0))).toBe(0x811c9dc5);
    expect(fnv1a32(new TextEncoder().encode('a'))).toBe(0xe40c292c); // the FNV-1a 32 test vector for "a"
  });

  it('sums counters', () => {
    const c = { loads: 1, operators: 2, eigenSolves: 3, fields: 4, rings: 5, strands: 6, styles: 1, buffers: 7 };
    expect(sumCounters([c, c])).toEqual({ loads: 2, operators: 4, eigenSolves: 6, fields: 8, rings: 10, strands: 12, styles: 2, buffers: 14 });
  });
});

describe('merged per-tube runs equal one run over all tubes', () => {
  let core: HairtubesCore;
  beforeAll(async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    core = await loadCoreNode();
  });

  function perTube(bytes: Uint8Array, params: GroomParamsPatch, order: (n: number) => number[]): TubeResult[] {
    const session = new CoreSession(core);
    session.loadMesh(bytes, 'auto');
    session.setParams(params);
    const out: TubeResult[] = [];
    for (const tube of order(session.tubeCount())) {
      session.setActiveTubes([tube]);
      const run = session.run({ debug: false });
      const stats = run.stats.tubes.find((t) => t.id === tube)!;
      out.push(stats.status === 'ok' ? { tube, stats, buffers: run.buffers } : { tube, stats });
    }
    session.dispose();
    return out;
  }

  function whole(bytes: Uint8Array, params: GroomParamsPatch) {
    const session = new CoreSession(core);
    session.loadMesh(bytes, 'auto');
    session.setParams(params);
    const run = session.run({ debug: false });
    session.dispose();
    return run;
  }

  const cases: Array<[string, GroomParamsPatch]> = [
    ['sample_groom.obj', {}],
    ['sample_groom.obj', { hairsPerTube: 300, seed: 11, jitter: 0.3 }],
    ['many_tubes.obj', { hairsPerTube: 150 }],
    ['nan.obj', {}],
    ['nonmanifold.obj', {}],
  ];
  it.each(cases)('%s %j', (name, params) => {
    const bytes = fixture(name);
    const reference = whole(bytes, params);
    // shuffled grooming order (as several workers deliver), merged back into tube order
    const results = perTube(bytes, params, (n) => [...Array(n).keys()].sort((a, b) => ((a * 7) % n) - ((b * 7) % n)));
    const merged = mergeTubeResults(results);
    expect(merged.stats.checksum).toBe(reference.stats.checksum);
    expect(merged.stats.totals).toMatchObject({
      tubes: reference.stats.totals.tubes,
      groomed: reference.stats.totals.groomed,
      failed: reference.stats.totals.failed,
      strands: reference.stats.totals.strands,
      points: reference.stats.totals.points,
    });
    // Byte-wise (toEqual on million-element typed arrays is far too slow).
    for (const key of STRAND_BUFFER_NAMES) expect(sameBytes(merged.buffers[key], reference.buffers[key]), key).toBe(true);
    expect(merged.stats.tubes.map((t) => t.status)).toEqual(reference.stats.tubes.map((t) => t.status));
  });

  it("carries the mesh's own warnings (the loaded report's) as one run over all tubes has them", () => {
    const bytes = new Uint8Array([...new TextEncoder().encode('frobnicate 1 2\n'), ...fixture('many_tubes.obj')]);
    const session = new CoreSession(core);
    session.loadMesh(bytes, 'obj');
    const { warnings } = session.report();
    session.dispose();
    const reference = whole(bytes, { hairsPerTube: 20 });
    const merged = mergeTubeResults(perTube(bytes, { hairsPerTube: 20 }, (n) => [...Array(n).keys()]), { warnings });
    expect(reference.stats.warnings).toEqual(["ignored 1 line with unknown statements (first: line 1 'frobnicate')"]);
    expect(merged.stats.warnings).toEqual(reference.stats.warnings);
  });
});

describe('positions boxes (web/core/positionsBox.ts): made by the workers, joined by the merge', () => {
  it('boxOf is the least and greatest of each axis, NaN left out of its axis; an empty box is +∞ … −∞', () => {
    const p = new Float32Array([1, -2, 3, -4, NaN, 6, 0.5, 8, -9, 7]);  // the trailing 7 is no point
    expect(boxOf(p)).toEqual([-4, -2, -9, 1, 8, 6]);
    expect(boxOf(new Float32Array(0))).toEqual(emptyBox());
    expect(boxOf(new Float32Array([NaN, 1, 2]))).toEqual([Infinity, 1, 2, -Infinity, 1, 2]);
  });

  it('the join of the parts\' boxes is the box of their concatenation, empty parts included', () => {
    const parts = [0, 1, 2, 3].map((k) => new Float32Array(30 * k).map((_, i) => Math.sin(i * 7.3 + k) * (k + 1) * 10));
    const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
    let at = 0;
    for (const p of parts) { all.set(p, at); at += p.length; }
    expect(joinBoxes(parts.map(boxOf))).toEqual(boxOf(all));
    expect(joinBoxes([])).toEqual(emptyBox());
  });

  it('isPositionsBox takes six numbers (±∞ too) and nothing else', () => {
    expect(isPositionsBox(emptyBox())).toBe(true);
    expect(isPositionsBox([0, 0, 0, 1, 1, 1])).toBe(true);
    for (const bad of [undefined, null, [0, 0, 0, 1, 1], [0, 0, 0, 1, 1, NaN], [0, 0, 0, 1, 1, '1'], 'box', new Float32Array(6)]) {
      expect(isPositionsBox(bad)).toBe(false);
    }
  });

  it('a merge remembers the box of its positions when every groomed tube brought one, and only then', () => {
    const boxed = (r: TubeResult): TubeResult => ({ ...r, positionsBox: boxOf(r.buffers!.positions) });
    const results = [boxed(okResult(2, 3, 4)), { tube: 1, stats: failedTubeStats(1, 'no-valid-field', 'tube 1: no field') }, boxed(okResult(0, 2, 4))];
    const merged = mergeTubeResults(results);
    expect(knownBox(merged.buffers.positions)).toEqual(boxOf(merged.buffers.positions));
    const partly = mergeTubeResults([boxed(okResult(0, 2, 4)), okResult(1, 1, 3)]);
    expect(knownBox(partly.buffers.positions)).toBeUndefined();
  });
});
