// The GPU display path's data (web/viewer/gpuStrands.ts, docs/method.md §12d) through the wasm core: a restyle's
// descriptions packed into the shader's textures, and the shown strands of the hair on screen gathered as its
// vertices, give the restyle's exact strands when each vertex is computed as the shader does (`shade` below
// states the shader's main() in JavaScript, reading the same texels), and when the CPU expansion (cpuExpand.ts,
// a software rasterizer's path) computes them. The GLSL itself is held to the core's points in headless Chromium
// (tests/e2e/gpu.e2e.ts).
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, type HairtubesCore, type StrandBuffers } from '../../web/core/session';
import { EXPANSION_TABLE_STEPS, SOURCE_EXPLICIT, readTubeExpansions, type TubeExpansion } from '../../web/core/expansion';
import { gatherDisplayVertices, GPU_TEXTURE_WIDTH, packDisplaySets, REF_SUM_T, retimeDisplayVertices, runSteps, strandsWithin, type DisplayPack, type DisplayVertices } from '../../web/viewer/gpuStrands';
import { rankByHash, strandHashes } from '../../web/viewer/displaySubset';
import { isPeriodicStrand, STRAND_STRAY } from '../../web/io/strandData';
import { expandVerticesOnCpu, expandVerticesOnCpuSteps } from '../../web/viewer/cpuExpand';

const fixture = (name: string) => new Uint8Array(readFileSync(fileURLToPath(new URL(`../../build/fixtures/${name}`, import.meta.url))));

const bitsToFloat = (u: number) => new Float32Array(new Uint32Array([u]).buffer)[0];

/** Vertex v of `vertices` as the display shader computes it: [x, y, z, t]. */
function shade(pack: DisplayPack, vertices: DisplayVertices, v: number): [number, number, number, number] {
  const tx = (i: number) => pack.data.subarray(4 * i, 4 * i + 4);
  const rec = (i: number) => pack.records.subarray(4 * i, 4 * i + 4);
  const hdr = (i: number) => pack.headers.subarray(4 * i, 4 * i + 4);
  const ref0 = vertices.refs[2 * v], local = vertices.refs[2 * v + 1];
  const set = ref0 & 0x7fffffff;
  const [h0, h1, h2, h3] = [hdr(4 * set), hdr(4 * set + 1), hdr(4 * set + 2), hdr(4 * set + 3)];
  const P = h0[0];
  const s = Math.floor(local / P), i = local - s * P;
  const rs = h0[3] + s;
  const r0 = rec(2 * rs), r1 = rec(2 * rs + 1);
  if (r0[2] === SOURCE_EXPLICIT >>> 0) {
    const e = tx(h3[0] + r0[3] * P + i);
    return [e[0], e[1], e[2], e[3]];
  }
  const source = r0[2] < 0x80000000 ? r0[2] : -1;
  const piece = tx(h1[3] + (r0[3] >>> 24));
  const n = piece[0], ring = piece[1], axis = piece[2];
  let j0 = source, j1 = source, f = 0;
  const r = bitsToFloat(r0[0]);
  if (source < 0) {
    const a = bitsToFloat(r0[1]) * (n / 6.2831853);
    const fl = Math.floor(a);
    f = a - fl;
    j0 = ((fl % n) + n) % n;
    j1 = (j0 + 1) % n;
  }
  const base = (k: number): number[] => {
    if (source >= 0) return [...tx(ring + j0 * P + k).subarray(0, 3)];
    const c = tx(axis + k), a = tx(ring + j0 * P + k), b = tx(ring + j1 * P + k);
    return [0, 1, 2].map((d) => c[d] + r * ((1 - f) * a[d] + f * b[d] - c[d]));
  };
  const p = base(i);
  const periodic = (h0[1] & 1) !== 0;
  let t = vertices.t[v];
  if ((ref0 & REF_SUM_T) !== 0) {
    let len = 0, lenHere = 0;
    let first = base(0), prev = first;
    for (let k = 1; k < P; k++) {
      const q = base(k);
      len += Math.hypot(q[0] - prev[0], q[1] - prev[1], q[2] - prev[2]);
      if (k === i) lenHere = len;
      prev = q;
    }
    if (periodic && P > 1) len += Math.hypot(first[0] - prev[0], first[1] - prev[1], first[2] - prev[2]);
    first = [];
    t = P === 1 ? 0 : len > 0 ? Math.min(1, lenHere / len) : i / (P - 1);
    if (periodic) t = Math.min(t, 0.99999994); else if (i === P - 1 && P > 1) t = 1;
  }
  const x = Math.min(Math.max(t * EXPANSION_TABLE_STEPS, 0), EXPANSION_TABLE_STEPS);
  const j = Math.min(Math.floor(x), EXPANSION_TABLE_STEPS - 1), fr = x - j;
  const ramp = [0, 1, 2].map((d) => tx(h2[0] + j)[d] + fr * (tx(h2[0] + j + 1)[d] - tx(h2[0] + j)[d]));
  if ((h0[1] & 2) !== 0) {
    const w = Math.min(1, bitsToFloat(h0[2]) * ramp[1]);
    const c = tx(h2[1] + (r0[3] & 0xffffff) * P + i);
    for (let d = 0; d < 3; d++) p[d] += w * (c[d] - p[d]);
  }
  if ((h0[1] & 4) !== 0) {
    const fade = [bitsToFloat(h1[0]), bitsToFloat(h1[1]), bitsToFloat(h1[2])];
    const noise = (lo: number, hi: number) => {
      const w = [0, 1, 2].map((k) => (fade[k] * (0.5 + ((lo >>> (8 * k)) & 255) / 256)) / (k + 1));
      const norm = 0.70710678 / (w[0] + w[1] + w[2]);
      return [0, 1, 2].map((k) => {
        const cs = tx((hi >>> (22 - 10 * k)) & 1023);
        return [norm * w[k] * cs[0], norm * w[k] * cs[1]];
      });
    };
    const n1 = noise(r1[0], r1[1]), n2 = noise(r1[2], r1[3]);
    const w01 = tx(h2[3] + 2 * i), w2 = tx(h2[3] + 2 * i + 1);
    const sc = [w01[0], w01[1], w01[2], w01[3], w2[0], w2[1]];
    const g = w2[2] * ramp[2];
    let a = 0, b = 0;
    for (let k = 0; k < 3; k++) {
      a += n1[k][0] * sc[2 * k] + n1[k][1] * sc[2 * k + 1];
      b += n2[k][0] * sc[2 * k] + n2[k][1] * sc[2 * k + 1];
    }
    const N = tx(h2[2] + 2 * i), B = tx(h2[2] + 2 * i + 1);
    for (let d = 0; d < 3; d++) p[d] += g * a * N[d] + g * b * B[d];
  }
  return [p[0], p[1], p[2], t];
}

describe('the GPU display path: packed descriptions and gathered vertices', () => {
  let core: HairtubesCore;
  let session: CoreSession;
  beforeAll(async () => {
    core = await loadCoreNode();
    session = new CoreSession(core);
    session.loadMesh(fixture('sample_groom.obj'), 'auto');
  });
  afterAll(() => session.dispose());

  /** Every tube's descriptions after the last run, in tube order. */
  const describeAll = (): TubeExpansion[] => {
    const sets: TubeExpansion[] = [];
    for (let tube = 0; tube < session.tubeCount(); tube++) sets.push(...readTubeExpansions(session.expansionWords(tube)));
    return sets;
  };

  /** The worst coordinate and t error over the gathered vertices, against `exact`, and the groom's diagonal. */
  const compare = (pack: DisplayPack, vertices: DisplayVertices, exact: StrandBuffers) => {
    let maxError = 0, maxTError = 0;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let v = 0; v < vertices.t.length; v++) {
      const got = shade(pack, vertices, v);
      const p = vertices.point[v];
      for (let d = 0; d < 3; d++) {
        const want = exact.positions[3 * p + d];
        maxError = Math.max(maxError, Math.abs(got[d] - want));
        lo[d] = Math.min(lo[d], want);
        hi[d] = Math.max(hi[d], want);
      }
      maxTError = Math.max(maxTError, Math.abs(got[3] - exact.t[p]));
    }
    return { maxError, maxTError, diagonal: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
  };

  it('a restyle shown over the hair on screen gives the restyle exactly: clump, frizz, strays that change length', () => {
    // The hair on screen: strays that change length (their t is a stray's), clumped and frizzed.
    session.setParams({ hairsPerTube: 200, clump: { count: 6, strength: 0.4 } as never, frizz: { amplitude: 0.05 } as never, strays: { percent: 4, amount: 0.8, length: 0.3 } as never });
    const onScreen = session.run({ debug: false, checksum: false }).buffers;
    // The restyle: other clumps, more frizz, fewer strays (some of the old strays are plain strands again).
    session.setParams({ clump: { count: 11, strength: 0.7 } as never, frizz: { amplitude: 0.14, frequency: 7 } as never, strays: { percent: 2, amount: 1.2, length: -0.2 } as never });
    const exact = session.run({ debug: false, checksum: false }).buffers;
    const sets = describeAll();
    const pack = packDisplaySets(sets);
    expect(pack.strandStart[sets.length]).toBe(onScreen.offsets.length - 1);
    const hashes = strandHashes(onScreen.tube);
    const order = rankByHash(hashes);
    const shown = Math.floor(order.length / 3);
    const wasStray = (s: number) => (onScreen.flags[s] & STRAND_STRAY) !== 0;
    const vertices = gatherDisplayVertices(onScreen.offsets, order, shown, pack.strandStart, onScreen.t, (s) => isPeriodicStrand(onScreen.flags, s), wasStray);
    // Some shown strands were strays changing length and are plain now: their t is summed again.
    let summed = 0;
    for (let rank = 0; rank < shown; rank++) if (wasStray(order[rank]) && (exact.flags[order[rank]] & STRAND_STRAY) === 0) summed++;
    expect(summed).toBeGreaterThan(10);
    const c = compare(pack, vertices, exact);
    expect(c.diagonal).toBeGreaterThan(1);
    expect(c.maxError).toBeLessThan(1e-5 * c.diagonal);
    expect(c.maxTError).toBeLessThan(1e-5);
    // The CPU expansion (a software rasterizer's display path) of the same vertices: the same strands.
    const positions = new Float32Array(vertices.t.length * 3), t = new Float32Array(vertices.t.length);
    expandVerticesOnCpu(sets, vertices, positions, t);
    let cpuError = 0, cpuTError = 0;
    vertices.point.forEach((p, v) => {
      for (let d = 0; d < 3; d++) cpuError = Math.max(cpuError, Math.abs(positions[3 * v + d] - exact.positions[3 * p + d]));
      cpuTError = Math.max(cpuTError, Math.abs(t[v] - exact.t[p]));
    });
    expect(cpuError).toBeLessThan(1e-5 * c.diagonal);
    expect(cpuTError).toBeLessThan(1e-5);
    // Put up a first frame's strands first, then the rest (HairView.showExpanded on a software rasterizer): the
    // first part stops at a strand's first vertex, the two parts give the bytes of one expansion.
    const first = strandsWithin(vertices.ends, 2 * 300);
    expect(first).toBeGreaterThan(5);
    expect(first).toBeLessThan(shown);
    const split = { positions: new Float32Array(positions.length), t: new Float32Array(t.length) };
    const mid = runSteps(expandVerticesOnCpuSteps(sets, vertices, split.positions, split.t, undefined, 0, first));
    expect(mid).toBe(vertices.index[vertices.ends[first]]);  // the next strand's first vertex (its first segment's)
    expect(split.t.subarray(mid).every((x) => x === 0)).toBe(true);  // nothing past it yet
    expect(runSteps(expandVerticesOnCpuSteps(sets, vertices, split.positions, split.t, undefined, mid))).toBe(vertices.t.length);
    expect(Buffer.from(split.positions.buffer).equals(Buffer.from(positions.buffer))).toBe(true);
    expect(Buffer.from(split.t.buffer).equals(Buffer.from(t.buffer))).toBe(true);
    // Retimed for other buffers of the same layout (the exact restyle's t and stray flags), the vertices are what a
    // fresh gather gives: a later restyle keeps its index and refs.
    const exactSumT = (s: number) => (exact.flags[s] & STRAND_STRAY) !== 0;
    const fresh = gatherDisplayVertices(exact.offsets, order, shown, pack.strandStart, exact.t, (s) => isPeriodicStrand(exact.flags, s), exactSumT);
    const retimed = gatherDisplayVertices(onScreen.offsets, order, shown, pack.strandStart, onScreen.t, (s) => isPeriodicStrand(onScreen.flags, s), wasStray);
    retimeDisplayVertices(retimed, exact.offsets, order, exact.t, exactSumT);
    expect([...retimed.t]).toEqual([...fresh.t]);
    expect([...retimed.refs]).toEqual([...fresh.refs]);
    expect([...retimed.index]).toEqual([...fresh.index]);
    // Without summing those strands' t again, they would be wrong: the flag matters.
    const naive = gatherDisplayVertices(onScreen.offsets, order, shown, pack.strandStart, onScreen.t, (s) => isPeriodicStrand(onScreen.flags, s), () => false);
    expect(compare(pack, naive, exact).maxTError).toBeGreaterThan(1e-3);
  });

  it('new strands of the same layout (density, jitter, seed, fracture) shown over the hair on screen, every t summed, are the new strands', () => {
    // The hair on screen: fractured, clumped, frizzed, with strays that change length.
    session.setParams({
      hairsPerTube: 160, fracture: { enabled: true, cells: 3 } as never, clump: { count: 5, strength: 0.5 } as never,
      frizz: { amplitude: 0.08 } as never, strays: { percent: 3, amount: 1, length: 0.4 } as never,
    });
    const onScreen = session.run({ debug: false, checksum: false }).buffers;
    const order = rankByHash(strandHashes(onScreen.tube));
    const shown = Math.floor(order.length / 8);  // `shade` sums a strand's P points for each of its P vertices
    for (const patch of [
      { density: { keys: [[0, 0.2], [0.6, 1], [1, 1]], interp: 'smooth' } },
      { jitter: 0.1, seed: 7 },
      { fracture: { separation: 0.5, taper: 0.4 } },
    ]) {
      session.setParams(patch as never);
      // As the worker previews (handler.ts): the strands rebuilt and described with the style deferred, then exact.
      session.run({ debug: false, checksum: false, deferStyle: true });
      const sets = describeAll();
      const exact = session.run({ debug: false, checksum: false }).buffers;
      expect(exact.offsets).toEqual(onScreen.offsets);  // the same layout
      const pack = packDisplaySets(sets);
      const vertices = gatherDisplayVertices(onScreen.offsets, order, shown, pack.strandStart, onScreen.t, (s) => isPeriodicStrand(onScreen.flags, s), () => true);
      const c = compare(pack, vertices, exact);
      expect(c.maxError, JSON.stringify(patch)).toBeLessThan(1e-5 * c.diagonal);
      expect(c.maxTError, JSON.stringify(patch)).toBeLessThan(1e-5);
      const positions = new Float32Array(vertices.t.length * 3), t = new Float32Array(vertices.t.length);
      const width = new Float32Array(vertices.t.length);  // for ribbons: the new strands' own widths
      expandVerticesOnCpu(sets, vertices, positions, t, width);
      let cpuError = 0, cpuTError = 0, widthError = 0, widest = 0;
      vertices.point.forEach((p, v) => {
        for (let d = 0; d < 3; d++) cpuError = Math.max(cpuError, Math.abs(positions[3 * v + d] - exact.positions[3 * p + d]));
        cpuTError = Math.max(cpuTError, Math.abs(t[v] - exact.t[p]));
        widthError = Math.max(widthError, Math.abs(width[v] - exact.width[p]));
        widest = Math.max(widest, exact.width[p]);
      });
      expect(cpuError, JSON.stringify(patch)).toBeLessThan(1e-5 * c.diagonal);
      expect(cpuTError, JSON.stringify(patch)).toBeLessThan(1e-5);
      expect(widest).toBeGreaterThan(0);
      expect(widthError, JSON.stringify(patch)).toBeLessThan(1e-4 * widest);
      // The t on screen is not the new strands' (which is why every strand's is summed again).
      const kept = gatherDisplayVertices(onScreen.offsets, order, shown, pack.strandStart, onScreen.t, (s) => isPeriodicStrand(onScreen.flags, s), (s) => (onScreen.flags[s] & STRAND_STRAY) !== 0);
      expect(compare(pack, kept, exact).maxTError, JSON.stringify(patch)).toBeGreaterThan(1e-4);
    }
    session.setParams({ fracture: { enabled: false } as never, clump: { count: 0 } as never, frizz: { amplitude: 0 } as never, strays: { percent: 0 } as never });
  });

  it('strandsWithin: the most ranked strands whose segments fit in an index count', () => {
    const ends = Uint32Array.from([0, 62, 124, 126, 188]);  // strands of 31, 31, 1 and 31 segments
    expect([0, 61, 62, 125, 126, 187, 188, 10_000].map((n) => strandsWithin(ends, n))).toEqual([0, 0, 1, 2, 3, 3, 4, 4]);
    expect(strandsWithin(ends, -1)).toBe(0);
    expect(strandsWithin(ends, NaN)).toBe(0);
    expect(strandsWithin(Uint32Array.from([0]), 100)).toBe(0);
  });

  it('gathers the shown strands in rank order with their segments, and packs every set within the texture rows', () => {
    session.setParams({ hairsPerTube: 50, strays: { percent: 0 } as never });
    const b = session.run({ debug: false, checksum: false }).buffers;
    const sets = describeAll();
    const pack = packDisplaySets(sets);
    const order = rankByHash(strandHashes(b.tube));
    const vertices = gatherDisplayVertices(b.offsets, order, 10, pack.strandStart, b.t, () => false, () => false);
    let at = 0;
    for (let rank = 0; rank < 10; rank++) {
      const s = order[rank], n = b.offsets[s + 1] - b.offsets[s];
      for (let i = 0; i < n; i++) expect(vertices.point[at + i]).toBe(b.offsets[s] + i);
      at += n;
      expect(vertices.ends[rank + 1]).toBe(2 * (at - (rank + 1)));  // n − 1 segments a strand, two indices each
    }
    expect(vertices.t.length).toBe(at);
    expect(pack.data.length % (4 * GPU_TEXTURE_WIDTH)).toBe(0);
    expect(pack.records.length).toBeGreaterThanOrEqual(8 * b.tube.length);
    const c = compare(pack, vertices, b);
    expect(c.maxError).toBeLessThan(1e-5 * c.diagonal);
  });
});
