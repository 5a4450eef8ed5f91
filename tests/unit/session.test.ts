// CoreSession on the real wasm core: grooming a fixture, the buffers being copies (never heap views), restyles
// reusing the cached parameterization, and failures arriving as HairtubesError with the core's code.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { STRAND_STRAY } from '../../web/io/strandData';
import { afterEach, beforeAll, describe, expect, it } from 'vitest';
import { HairtubesError } from '../../web/core/errors';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import {
  CoreSession,
  DEBUG_LAYER_NAMES,
  type GroomParamsPatch,
  type HairtubesCore,
  STRAND_BUFFER_NAMES,
  type StrandBuffers,
  transferList,
} from '../../web/core/session';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = here('../../build/fixtures/');

interface ManifestEntry {
  file: string;
  tubes: number;
  expected: string[];
  fileError: string | null;
}
function manifest(): ManifestEntry[] {
  return (JSON.parse(readFileSync(`${fixtures}manifest.json`, 'utf8')) as { files: ManifestEntry[] }).files;
}
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));

/** Bounding box of the `v` lines of an OBJ. */
function objBounds(bytes: Uint8Array): { min: number[]; max: number[] } {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (const line of new TextDecoder().decode(bytes).split('\n')) {
    if (!line.startsWith('v ')) continue;
    const xyz = line.trim().split(/\s+/).slice(1, 4).map(Number);
    for (let a = 0; a < 3; a++) {
      min[a] = Math.min(min[a], xyz[a]);
      max[a] = Math.max(max[a], xyz[a]);
    }
  }
  return { min, max };
}

function expectConsistent(b: StrandBuffers): void {
  const S = b.offsets.length - 1;
  const P = b.positions.length / 3;
  expect(Number.isInteger(P)).toBe(true);
  expect(b.offsets[0]).toBe(0);
  expect(b.offsets[S]).toBe(P);
  for (let s = 0; s < S; s++) expect(b.offsets[s + 1]).toBeGreaterThan(b.offsets[s]);
  expect(b.tube.length).toBe(S);
  expect(b.r.length).toBe(S);
  expect(b.theta.length).toBe(S);
  expect(b.flags.length).toBe(S);
  expect(b.rootUV.length).toBe(2 * S);
  expect(b.color.length).toBe(3 * S);
  expect(b.t.length).toBe(P);
  expect(b.width.length).toBe(P);
}

describe('CoreSession', () => {
  let core: HairtubesCore;
  const sessions: CoreSession[] = [];
  const open = () => {
    const s = new CoreSession(core);
    sessions.push(s);
    return s;
  };

  beforeAll(async () => {
    core = await loadCoreNode();
  });
  afterEach(() => {
    for (const s of sessions.splice(0)) s.dispose();
  });

  it('grooms tube_quads.obj: hairsPerTube strands, consistent offsets, finite points inside the tube', () => {
    const bytes = fixture('tube_quads.obj');
    const s = open();
    s.loadMesh(bytes, 'obj');
    s.setParams({ hairsPerTube: 1000, isolines: 20 });
    const { stats, buffers } = s.run();

    expect(stats.tubes).toHaveLength(1);
    expect(stats.tubes[0].status).toBe('ok');
    expect(stats.tubes[0].strands).toBe(1000);
    expect(stats.tubes[0].rings).toBe(20);
    expect(stats.totals).toMatchObject({ tubes: 1, groomed: 1, failed: 0, strands: 1000 });
    expect(buffers.offsets.length).toBe(1001);
    expectConsistent(buffers);
    expect(buffers.positions.length / 3).toBe(stats.totals.points);
    // One point per ring (upsample 1): every strand has 20 points.
    for (let i = 0; i < 1000; i++) expect(buffers.offsets[i + 1] - buffers.offsets[i]).toBe(20);
    expect(new Set(buffers.tube)).toEqual(new Set([0]));

    const { min, max } = objBounds(bytes);
    const eps = 1e-4;
    for (let p = 0; p < buffers.positions.length / 3; p++) {
      for (let a = 0; a < 3; a++) {
        const v = buffers.positions[3 * p + a];
        expect(Number.isFinite(v)).toBe(true);
        if (v < min[a] - eps || v > max[a] + eps) throw new Error(`point ${p} axis ${a} = ${v} outside [${min[a]}, ${max[a]}]`);
      }
    }
    // Per-point t runs 0 → 1 along each strand; r in [0,1], θ in [0, 2π).
    for (let i = 0; i < 1000; i++) {
      expect(buffers.t[buffers.offsets[i]]).toBe(0);
      expect(buffers.t[buffers.offsets[i + 1] - 1]).toBeCloseTo(1, 6);
      expect(buffers.r[i]).toBeGreaterThanOrEqual(0);
      expect(buffers.r[i]).toBeLessThanOrEqual(1 + 1e-6);
      expect(buffers.theta[i]).toBeGreaterThanOrEqual(0);
      expect(buffers.theta[i]).toBeLessThan(2 * Math.PI + 1e-6);
    }
  });

  it('copies every buffer out of the heap once; a later run does not change them', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    s.setParams({ hairsPerTube: 400 });
    const first = s.run();
    const heap = (core as unknown as { HEAP8?: Int8Array }).HEAP8?.buffer;
    for (const group of [first.buffers, first.debug] as unknown as Array<Record<string, ArrayBufferView>>) {
      for (const [name, view] of Object.entries(group)) {
        expect(view.byteOffset, name).toBe(0);
        expect(view.buffer.byteLength, name).toBe(view.byteLength);
        if (heap) expect(view.buffer, name).not.toBe(heap);
      }
    }
    const saved = first.buffers.positions.slice();
    const savedOffsets = first.buffers.offsets.slice();
    s.setParams({ hairsPerTube: 300, seed: 9 });
    const second = s.run();
    expect(second.stats.totals.strands).toBe(300);
    expect(first.buffers.positions).toEqual(saved);
    expect(first.buffers.offsets).toEqual(savedOffsets);
    expect(first.buffers.offsets.length).toBe(401);
  });

  it('styled points are copied set by set as the core styles them when read: they equal the core\'s concatenation', () => {
    // Many strand sets (a branching tube's tip paths, several tubes), clumps, frizz and strays that change length
    // (so t and width are styled too); the raw binding's buffer(name) concatenates in the core, apart from the copy.
    const bytes = fixture('fork_irregular.obj');
    const style = { hairsPerTube: 300, clump: { count: 6, strength: 0.6 }, frizz: { amplitude: 0.2 }, strays: { percent: 10, length: 0.4 } };
    const s = open();
    s.loadMesh(bytes, 'obj');
    s.setParams(style);
    const { buffers, stats } = s.run();
    const raw = new core.Pipeline();
    try {
      expect(JSON.parse(raw.loadMesh(bytes, 'obj')).ok).toBe(true);
      expect(JSON.parse(raw.setParams(JSON.stringify(style))).ok).toBe(true);
      expect(JSON.parse(raw.run()).ok).toBe(true);
      expect(raw.pointSpanCount(), 'more than one set').toBeGreaterThan(1);
      expect(stats.tubes.reduce((n, t) => n + t.strays, 0), 'strays styled').toBeGreaterThan(0);
      for (const name of ['positions', 't', 'width'] as const) {
        expect(buffers[name].length, name).toBeGreaterThan(0);
        expect(buffers[name], name).toEqual(raw.buffer(name).slice());
      }
      expect(stats.checksum).toBe(JSON.parse(raw.stats()).checksum);
    } finally {
      raw.delete();
    }
  });

  it('per-strand attributes are copied set by set from the sets (strandSpan): the core\'s concatenation, across restyles', () => {
    // Several sets (a fork's tip paths, a fractured tube's cells, cards); a restyle of new strands recycles the
    // arrays, one that keeps them reuses the held copy; each result equals the raw binding's buffer(name).
    const bytes = fixture('fork_irregular.obj');
    const steps: GroomParamsPatch[] = [
      { hairsPerTube: 300, fracture: { enabled: true, cells: 4 } },
      { density: { keys: [[0, 0.2], [1, 1]], interp: 'smooth' } },
      { frizz: { amplitude: 0.2 } },  // the same strands: r, θ, root UV and colour unchanged
      { hairsPerTube: 250, fracture: { enabled: false } },
    ];
    const s = open();
    s.loadMesh(bytes, 'obj');
    const raw = new core.Pipeline();
    try {
      expect(JSON.parse(raw.loadMesh(bytes, 'obj')).ok).toBe(true);
      let held: StrandBuffers | undefined;
      let last: StrandBuffers | undefined;
      for (const step of steps) {
        s.setParams(step);
        const { buffers } = s.run({ debug: false, checksum: false, reuse: held, recycle: held });
        expect(JSON.parse(raw.setParams(JSON.stringify(step))).ok).toBe(true);
        expect(JSON.parse(raw.run()).ok).toBe(true);
        expect(raw.pointSpanCount(), 'more than one set').toBeGreaterThan(1);
        for (const name of ['r', 'theta', 'rootUV', 'color'] as const) {
          expect(buffers[name].length, name).toBe((buffers.offsets.length - 1) * { r: 1, theta: 1, rootUV: 2, color: 3 }[name]);
          expect(buffers[name], `${name} after ${JSON.stringify(step)}`).toEqual(raw.buffer(name).slice());
        }
        if ('frizz' in step) expect(buffers.r, 'the held copy, not a new one').toBe(last!.r);
        last = buffers;
        held = buffers;
      }
    } finally {
      raw.delete();
    }
  });

  it('run({ patchTimes }) copies the named strands\' t and width with their sets: the full copy\'s, in any set, styled or not', () => {
    // Several strand sets (a fork's tip paths and other tubes), strays that change length, frizz and clumps; then
    // the style off. The patch is asked with the core's flags, after leaveOut.
    const s = open();
    s.loadMesh(fixture('fork_irregular.obj'), 'obj');
    const cases = [
      { hairsPerTube: 300, clump: { count: 6, strength: 0.6 }, frizz: { amplitude: 0.2 }, strays: { percent: 10, length: 0.4 } },
      { frizz: { amplitude: 0 }, clump: { count: 0 }, strays: { percent: 0 } },
    ];
    for (const patch of cases) {
      s.setParams(patch);
      const full = s.run({ debug: false });
      const order: string[] = [];
      let flagsSeen: number[] = [];
      const S = full.buffers.offsets.length - 1;
      // Strays, and every 37th strand besides: strands of every set.
      const wanted = (flags: Uint32Array) => {
        order.push('patchTimes');
        flagsSeen = [...flags];
        return Uint32Array.from([...flags.keys()].filter((k) => (flags[k] & STRAND_STRAY) !== 0 || k % 37 === 5));
      };
      const left = s.run({ debug: false, leaveOut: () => { order.push('leaveOut'); return ['t', 'width']; }, patchTimes: wanted });
      expect(order).toEqual(['leaveOut', 'patchTimes']);
      expect(flagsSeen).toEqual([...full.buffers.flags]);
      expect(left.buffers.t).toHaveLength(0);
      const p = left.timesPatch!;
      expect(p.strands.length).toBeGreaterThanOrEqual(Math.floor(S / 37));
      expect(p.strands[p.strands.length - 1]).toBeGreaterThan(S - 38);
      const o = full.buffers.offsets;
      let at = 0;
      for (const k of p.strands) {
        const n = o[k + 1] - o[k];
        expect(p.t.subarray(at, at + n), `t of strand ${k}`).toEqual(full.buffers.t.subarray(o[k], o[k + 1]));
        expect(p.width.subarray(at, at + n), `width of strand ${k}`).toEqual(full.buffers.width.subarray(o[k], o[k + 1]));
        at += n;
      }
      expect(at).toBe(p.t.length);
      expect(left.stats.checksum).toBe(full.stats.checksum);
      // Out of order: refused, naming the strand.
      expect(() => s.run({ debug: false, patchTimes: () => Uint32Array.of(3, 2) })).toThrow(/strand 2 out of order/);
      expect(s.run({ debug: false, patchTimes: () => null }).timesPatch).toBeUndefined();
    }
  });

  it('run({ leaveOut }) asks after the core ran and leaves those arrays empty; a later reuse copies them again', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    s.setParams({ hairsPerTube: 200 });
    const full = s.run({ debug: false });
    let strandsWhenAsked = -1;
    s.setParams({ frizz: { amplitude: 0.2 } });
    const left = s.run({ debug: false, leaveOut: () => { strandsWhenAsked = s.counters().strands; return ['t', 'width', 'r']; } });
    expect(strandsWhenAsked).toBe(s.counters().strands);  // asked after the core's run
    expect(left.buffers.t).toHaveLength(0);
    expect(left.buffers.width).toHaveLength(0);
    expect(left.buffers.r).toHaveLength(0);
    expect(left.buffers.theta).toEqual(full.buffers.theta);
    expect(left.buffers.positions).not.toEqual(full.buffers.positions);
    const again = s.run({ debug: false, reuse: left.buffers });
    expect(again.buffers.t).toEqual(full.buffers.t);
    expect(again.buffers.r).toEqual(full.buffers.r);
    expect(again.buffers.theta).toBe(left.buffers.theta);
  });

  it('run({ reuse }) copies out only the arrays the core rewrote, and the result equals a fresh groom', () => {
    const bytes = fixture('tube_quads.obj');
    const s = open();
    s.loadMesh(bytes, 'obj');
    s.setParams({ hairsPerTube: 400 });
    const first = s.run({ debug: false });
    // Frizz moves the points: positions and labels are new copies, t, width and the per-strand arrays are held.
    s.setParams({ frizz: { amplitude: 0.2 } });
    const frizzed = s.run({ debug: false, reuse: first.buffers });
    expect(frizzed.buffers.positions).not.toBe(first.buffers.positions);
    expect(frizzed.buffers.flags).not.toBe(first.buffers.flags);
    for (const name of ['t', 'width', 'r', 'theta', 'rootUV', 'color', 'offsets', 'tube'] as const) {
      expect(frizzed.buffers[name], name).toBe(first.buffers[name]);
    }
    // Strays that change length rewrite t and width; a new hair count rewrites everything.
    s.setParams({ strays: { percent: 20, length: 0.5 } });
    const strays = s.run({ debug: false, reuse: frizzed.buffers });
    expect(strays.buffers.t).not.toBe(frizzed.buffers.t);
    expect(strays.buffers.r).toBe(frizzed.buffers.r);
    s.setParams({ hairsPerTube: 300 });
    const fewer = s.run({ debug: false, reuse: strays.buffers });
    expect(fewer.buffers.r).not.toBe(strays.buffers.r);
    expect(fewer.buffers.r.length).toBe(300);
    // Only the previous run's buffers can be reused, and a transferred (detached) array is copied again.
    const stale = s.run({ debug: false, reuse: first.buffers });
    expect(stale.buffers.t).not.toBe(first.buffers.t);
    structuredClone(stale.buffers.t, { transfer: [stale.buffers.t.buffer] });
    const afterTransfer = s.run({ debug: false, reuse: stale.buffers });
    expect(afterTransfer.buffers.t.length).toBe(fewer.buffers.t.length);
    expect(afterTransfer.buffers.t).toEqual(fewer.buffers.t);
    expect(afterTransfer.buffers.r).toBe(stale.buffers.r);

    const fresh = open();
    fresh.loadMesh(bytes, 'obj');
    fresh.setParams(s.params());
    const expected = fresh.run({ debug: false });
    for (const name of STRAND_BUFFER_NAMES) expect(afterTransfer.buffers[name], name).toEqual(expected.buffers[name]);
    expect(afterTransfer.stats.checksum).toBe(expected.stats.checksum);
    // checksum: false leaves the hash out and nothing else.
    const unhashed = s.run({ debug: false, checksum: false });
    expect(unhashed.stats.checksum).toBe('');
    expect({ ...unhashed.stats, checksum: expected.stats.checksum, totals: { ...unhashed.stats.totals, ms: 0 }, tubes: [] })
      .toEqual({ ...expected.stats, totals: { ...expected.stats.totals, ms: 0 }, tubes: [], counters: unhashed.stats.counters });
    expect(unhashed.stats.totals.points).toBe(expected.stats.totals.points);
  });

  it('run({ recycle }) copies the rewritten arrays into the given ones, and the result equals a fresh groom', () => {
    const bytes = fixture('tube_quads.obj');
    const s = open();
    s.loadMesh(bytes, 'obj');
    s.setParams({ hairsPerTube: 400 });
    const first = s.run({ debug: false });
    const firstPositions = first.buffers.positions.buffer;
    // Frizz rewrites positions, flags and clump: they land in the recycled arrays; t and the rest are reused as is.
    s.setParams({ frizz: { amplitude: 0.2 } });
    const frizzed = s.run({ debug: false, reuse: first.buffers, recycle: first.buffers });
    expect(frizzed.buffers.positions.buffer).toBe(firstPositions);
    expect(frizzed.buffers.flags.buffer).toBe(first.buffers.flags.buffer);
    for (const name of ['t', 'width', 'r', 'offsets'] as const) expect(frizzed.buffers[name], name).toBe(first.buffers[name]);

    // Fewer hairs: every array is rewritten and fits in the recycled one (a view of its first elements).
    s.setParams({ hairsPerTube: 300 });
    const held = { ...frizzed.buffers };
    const fewer = s.run({ debug: false, reuse: frizzed.buffers, recycle: frizzed.buffers });
    expect(fewer.buffers.r.length).toBe(300);
    expect(fewer.buffers.r.buffer).toBe(held.r.buffer);
    expect(fewer.buffers.positions.buffer).toBe(firstPositions);
    expect(fewer.buffers.positions.length).toBeLessThan(held.positions.length);

    // Not written into: an array returned as reused (offsets, which a frizz change leaves, offered for flags), one
    // of another type (a Float32Array for clump) and a detached one (positions, transferred): fresh copies instead.
    s.setParams({ frizz: { amplitude: 0.3 } });
    const offsets = fewer.buffers.offsets.slice();
    structuredClone(fewer.buffers.positions, { transfer: [fewer.buffers.positions.buffer] });
    const odd = { positions: fewer.buffers.positions, flags: fewer.buffers.offsets, clump: new Float32Array(4096) as unknown as Uint32Array };
    const restyled = s.run({ debug: false, reuse: fewer.buffers, recycle: odd });
    expect(restyled.buffers.offsets).toBe(fewer.buffers.offsets);
    expect(restyled.buffers.offsets).toEqual(offsets);
    expect(restyled.buffers.flags.buffer).not.toBe(fewer.buffers.offsets.buffer);
    expect(restyled.buffers.clump).toBeInstanceOf(Uint32Array);
    expect(restyled.buffers.clump.buffer).not.toBe(odd.clump.buffer);
    expect(restyled.buffers.positions.length).toBe(fewer.buffers.t.length * 3);

    // More hairs than the recycled arrays hold: fresh copies.
    s.setParams({ hairsPerTube: 500 });
    const more = s.run({ debug: false, reuse: restyled.buffers, recycle: restyled.buffers });
    expect(more.buffers.positions.buffer).not.toBe(restyled.buffers.positions.buffer);
    expect(more.buffers.r.length).toBe(500);

    const fresh = open();
    fresh.loadMesh(bytes, 'obj');
    fresh.setParams(s.params());
    const expected = fresh.run({ debug: false });
    for (const name of STRAND_BUFFER_NAMES) expect(more.buffers[name], name).toEqual(expected.buffers[name]);
  });

  it('transferList gives each copied ArrayBuffer once', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    s.setParams({ hairsPerTube: 100 });
    const { buffers, debug } = s.run();
    const list = transferList(buffers, debug);
    expect(list).toHaveLength(STRAND_BUFFER_NAMES.length + DEBUG_LAYER_NAMES.length);
    expect(new Set(list).size).toBe(list.length);
    for (const b of list) expect(b).toBeInstanceOf(ArrayBuffer);
    expect(list).toContain(buffers.positions.buffer);
    expect(list).toContain(debug.field.buffer);
  });

  it('debug layers describe the clean mesh of the tube', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    s.setParams({ hairsPerTube: 100 });
    const { debug } = s.run();
    expect(debug.meshPositions.length).toBe(2304 * 3);
    expect(debug.vertexTube.length).toBe(2304);
    expect(debug.field.length).toBe(2304);
    for (const v of debug.field) {
      expect(v).toBeGreaterThanOrEqual(0);
      expect(v).toBeLessThanOrEqual(1);
    }
    // 24 × 95 quads, fan-triangulated for display: two triangles each.
    expect(debug.meshTriangles.length).toBe(24 * 95 * 2 * 3);
  });

  it('restyle (hairsPerTube) reuses the parameterization: no new operators, eigen solves or fields', () => {
    const s = open();
    s.loadMesh(fixture('tube_bent_tapered.obj'), 'obj');
    s.setParams({ hairsPerTube: 800 });
    const cold = s.run().stats;
    const before = s.counters();
    expect(before).toEqual(cold.counters);
    expect(before.fields).toBeGreaterThanOrEqual(1);
    s.setParams({ hairsPerTube: 500 });
    const warm = s.run().stats;
    const after = s.counters();
    expect(warm.totals.strands).toBe(500);
    expect(after.operators).toBe(before.operators);
    expect(after.eigenSolves).toBe(before.eigenSolves);
    expect(after.fields).toBe(before.fields);
    expect(after.rings).toBe(before.rings);
    expect(after.strands).toBeGreaterThan(before.strands);
  });

  it('report() describes the tube: counts, face sizes, two boundary loops, open-both', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    const report = s.report();
    expect(report.clean.inputVertices).toBe(2304);
    expect(report.clean.nonFiniteVertices).toBe(0);
    expect(report.tubes).toHaveLength(1);
    const t = report.tubes[0];
    expect(t).toMatchObject({ id: 0, vertices: 2304, faces: 24 * 95, faceSizes: { '4': 24 * 95 }, genus: 0, euler: 0 });
    expect(t.boundaryLoops).toEqual([24, 24]);
    expect(t.class).toBe('open-both');
  });

  it('params() returns the full object and setParams applies only the given keys', () => {
    const s = open();
    const defaults = s.params();
    expect(defaults).toMatchObject({ lambda: 1.5, hairsPerTube: 4000, isolines: 32, pointsPerRing: 24, seed: 1 });
    s.setParams({ seed: 7, isolines: 'auto' });
    expect(s.params()).toEqual({ ...defaults, seed: 7, isolines: 'auto' });
  });

  it('invalid params are a HairtubesError invalid-argument naming the key, and change nothing', () => {
    const s = open();
    const before = s.params();
    for (const patch of [{ hairsPerTube: -5 }, { noSuchKey: 1 }, { spacing: 'diagonal' }] as Array<Record<string, unknown>>) {
      let error: unknown;
      try {
        s.setParams(patch);
      } catch (e) {
        error = e;
      }
      expect(error).toBeInstanceOf(HairtubesError);
      expect((error as HairtubesError).code).toBe('invalid-argument');
      expect((error as HairtubesError).message).toContain(Object.keys(patch)[0]);
    }
    expect(s.params()).toEqual(before);
  });

  it('bad files give a HairtubesError with the manifest code and keep the previous mesh', () => {
    const bad = manifest().filter((e) => e.fileError !== null);
    expect(bad.length).toBeGreaterThanOrEqual(3);
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    for (const entry of bad) {
      let error: unknown;
      try {
        s.loadMesh(fixture(entry.file), 'auto');
      } catch (e) {
        error = e;
      }
      expect(error, entry.file).toBeInstanceOf(HairtubesError);
      expect((error as HairtubesError).code, entry.file).toBe(entry.fileError);
      expect((error as HairtubesError).message.length).toBeGreaterThan(0);
      expect(s.tubeCount(), entry.file).toBe(1);
    }
    s.setParams({ hairsPerTube: 100 });
    expect(s.run().stats.totals.groomed).toBe(1);
  });

  it('run() without a mesh is a HairtubesError', () => {
    const s = open();
    expect(() => s.run()).toThrow(HairtubesError);
  });

  it('a file with a NaN tube still grooms the good tube', () => {
    const entry = manifest().find((e) => e.file === 'nan.obj')!;
    expect(entry.expected).toEqual(['ok', 'non-finite']);
    const s = open();
    s.loadMesh(fixture('nan.obj'), 'obj');
    s.setParams({ hairsPerTube: 300 });
    const { stats, buffers } = s.run();
    expect(stats.tubes.map((t) => t.status)).toEqual(entry.expected);
    const bad = stats.tubes[1];
    expect(bad.message).toBeTruthy();
    expect(stats.totals).toMatchObject({ tubes: 2, groomed: 1, failed: 1, strands: 300 });
    expect(buffers.offsets.length).toBe(301);
    expect(new Set(buffers.tube)).toEqual(new Set([stats.tubes[0].id]));
    for (const v of buffers.positions) expect(Number.isFinite(v)).toBe(true);
    expect(s.report().tubes[1].nonFinite).toBe(true);
  });

  it('loadIndexed: a quad tube given as positions + indices grooms like the OBJ', () => {
    const text = new TextDecoder().decode(fixture('tube_quads.obj'));
    const positions: number[] = [];
    const indices: number[] = [];
    const sizes: number[] = [];
    for (const line of text.split('\n')) {
      const parts = line.trim().split(/\s+/);
      if (parts[0] === 'v') positions.push(...parts.slice(1, 4).map(Number));
      if (parts[0] === 'f') {
        const corners = parts.slice(1).map((c) => Number(c.split('/')[0]) - 1);
        indices.push(...corners);
        sizes.push(corners.length);
      }
    }
    const s = open();
    s.loadIndexed(new Float32Array(positions), new Uint32Array(indices), new Uint32Array(sizes));
    s.setParams({ hairsPerTube: 200 });
    const { stats } = s.run();
    expect(stats.tubes[0]).toMatchObject({ status: 'ok', vertices: 2304, faces: 24 * 95, strands: 200 });
    expect(() => s.loadIndexed(new Float32Array(4), new Uint32Array(0))).toThrow(HairtubesError);
  });

  it('field(), matrixMarket() and fileVertexMap() parse', () => {
    const s = open();
    s.loadMesh(fixture('tube_quads.obj'), 'obj');
    s.setParams({ hairsPerTube: 100 });
    s.run();
    const field = s.field();
    expect(field.tubes).toHaveLength(1);
    expect(field.tubes[0].vertices).toHaveLength(2304);
    expect(field.tubes[0].values).toHaveLength(2304);
    expect(Math.min(...field.tubes[0].values)).toBeCloseTo(0, 9);
    expect(Math.max(...field.tubes[0].values)).toBeCloseTo(1, 9);
    expect(s.matrixMarket(false)).toMatch(/^%%MatrixMarket matrix coordinate real symmetric\n/);
    expect(s.matrixMarket(true)).toMatch(/^%%MatrixMarket/);
    const map = s.fileVertexMap();
    expect(map.fileToRow).toHaveLength(2304);
    expect(new Set(map.fileToRow).size).toBe(2304);
  });

  it('dispose() frees the pipeline; later calls are a HairtubesError', () => {
    const s = new CoreSession(core);
    s.dispose();
    expect(() => s.params()).toThrow(HairtubesError);
    s.dispose(); // twice is harmless
  });
});
