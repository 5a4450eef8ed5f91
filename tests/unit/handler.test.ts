// The worker's message handler (web/core/handler.ts), called directly — no Worker: load, groom one tube at a time
// with streamed results, latest wins (a newer groom or a cancel stops the stale job at the next tube), errors as
// data, fatal errors for a dead core, and transfer lists holding only copies. On the real wasm core, and on a small
// scripted session (the protocol logic does not need the core).
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it, vi } from 'vitest';
import { Handler, type SessionLike, strandsFlagged, unionAscending, windowVertexLayers } from '../../web/core/handler';
import { boxOf } from '../../web/core/positionsBox';
import { mergeTubeFields } from '../../web/viewer/debugLayers';
import type { MainToWorker, WorkerToMain } from '../../web/core/protocol';
import { CoreSession, type GroomParamsPatch, type HairtubesCore, type RunOptions } from '../../web/core/session';
import { ScriptedSession, scriptedMeshBytes } from './support/scriptedSession';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = process.env.HAIRTUBES_FIXTURES_DIR ?? here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));

interface Sent {
  message: WorkerToMain;
  transfer: Transferable[];
}

/** A handler whose posts are recorded, structured-cloned with their transfer lists the way postMessage does. */
function harness(session: SessionLike) {
  const sent: Sent[] = [];
  const handler = new Handler(session, (message, transfer = []) => {
    sent.push({ message: structuredClone(message, { transfer }), transfer });
  });
  const of = <T extends WorkerToMain['type']>(type: T) =>
    sent.filter((s) => s.message.type === type).map((s) => s.message as Extract<WorkerToMain, { type: T }>);
  return { handler, sent, of };
}

// --- the scripted session (tests/unit/support/scriptedSession.ts) ---------------------------------------------------


const scriptedMesh = (tubes: number): MainToWorker => ({
  type: 'load', id: 1, source: { kind: 'file', name: 'scripted.obj', format: 'obj', bytes: scriptedMeshBytes(tubes) },
});
const groom = (jobId: number, tubes: number[], params: GroomParamsPatch = {}): MainToWorker => ({
  type: 'groom', id: 100 + jobId, jobId, params, tubes,
});

describe('the strands of a times patch', () => {
  it('strandsFlagged lists the strands with the bit, ascending; unionAscending merges two such lists', () => {
    expect([...strandsFlagged(Uint32Array.of(0, 2, 3, 1, 2, 6), 2)]).toEqual([1, 2, 4, 5]);
    expect([...strandsFlagged(new Uint32Array(0), 2)]).toEqual([]);
    expect([...unionAscending(Uint32Array.of(1, 4, 9), Uint32Array.of(0, 4, 5, 12))]).toEqual([0, 1, 4, 5, 9, 12]);
    expect([...unionAscending(Uint32Array.of(3), new Uint32Array(0))]).toEqual([3]);
    expect([...unionAscending(new Uint32Array(0), Uint32Array.of(0, 7))]).toEqual([0, 7]);
    expect([...unionAscending(Uint32Array.of(2, 3), Uint32Array.of(2, 3))]).toEqual([2, 3]);
  });
});

describe('windowVertexLayers', () => {
  const N = NaN;
  it('cuts field, segment and geodesic to the window any of them has values in, and says where it starts', () => {
    const w = windowVertexLayers({
      field: new Float32Array([N, N, 0, 0.5, 1, N, N, N]),
      segment: new Float32Array([N, N, N, 2, 2, 2, N, N]),
      geodesic: new Float32Array(0), // not computed: stays empty
    });
    expect(w.vertexStart).toBe(2);
    expect([...w.field]).toEqual([0, 0.5, 1, N]);
    expect([...w.segment]).toEqual([N, 2, 2, 2]);
    expect(w.geodesic.length).toBe(0);
    // Placed back through vertexTube, the window gives the full-length field again.
    const vertexTube = new Uint32Array([0, 0, 3, 3, 3, 3, 1, 1]);
    expect([...mergeTubeFields([{ tube: 3, values: w.field, start: w.vertexStart }], vertexTube)]).toEqual([N, N, 0, 0.5, 1, N, N, N]);
    const none = windowVertexLayers({ field: new Float32Array([N, N]), segment: new Float32Array([N, N]), geodesic: new Float32Array([N, N]) });
    expect([none.vertexStart, none.field.length, none.segment.length, none.geodesic.length]).toEqual([0, 0, 0, 0]);
  });
});

describe('Handler (scripted session)', () => {
  it('announces itself with the default parameters', () => {
    const { handler, of } = harness(new ScriptedSession());
    handler.ready('test');
    expect(of('ready')).toEqual([{ type: 'ready', version: 'test', params: { hairsPerTube: 3, seed: 1 } }]);
  });

  it('loads, then grooms its tubes one at a time, streaming each, then says done', async () => {
    const { handler, of, sent } = harness(new ScriptedSession());
    await handler.handle(scriptedMesh(5));
    expect(of('loaded')[0].result.tubeCount).toBe(5);
    await handler.handle(groom(1, [0, 2, 4], { hairsPerTube: 2 }));
    const tubes = of('tube');
    expect(tubes.map((m) => m.result.tube)).toEqual([0, 2, 4]);
    for (const m of tubes) {
      expect(m.jobId).toBe(1);
      expect(m.result.stats.strands).toBe(2);
      expect(m.result.buffers?.offsets.length).toBe(3);
      expect(m.result.debug?.field).toBeInstanceOf(Float32Array);
    }
    // progress announces each tube before it runs; done comes last
    const order = sent.map((s) => s.message.type).filter((t) => t !== 'loaded');
    expect(order).toEqual(['progress', 'tube', 'progress', 'tube', 'progress', 'tube', 'done']);
    expect(of('done')[0]).toMatchObject({ id: 101, jobId: 1, cancelled: false, params: { hairsPerTube: 2 } });
  });

  it('sends a tube\'s debug layers only when the app does not hold their current version', async () => {
    const { handler, of } = harness(new ScriptedSession());
    await handler.handle(scriptedMesh(3));
    await handler.handle(groom(1, [0, 1, 2]));
    const first = of('tube');
    expect(first.every((m) => m.result.debug !== undefined && typeof m.debugVersion === 'string')).toBe(true);
    const held = Object.fromEntries(first.map((m) => [m.result.tube, m.debugVersion!]));
    await handler.handle({ ...groom(2, [0, 1, 2], { hairsPerTube: 4 }), debugVersions: { 0: held[0], 2: held[2] } } as MainToWorker);
    const second = of('tube').filter((m) => m.jobId === 2);
    expect(second.map((m) => m.result.debug !== undefined)).toEqual([false, true, false]);
    expect(second[1].debugVersion).toBe(held[1]);
    expect(second.every((m) => m.result.buffers !== undefined)).toBe(true);
    await handler.handle({ ...groom(3, [0], {}), debug: false } as MainToWorker);
    expect(of('tube').filter((m) => m.jobId === 3)[0].result.debug).toBeUndefined();
  });

  it('a newer groom stops the stale job at the next tube (latest wins)', async () => {
    const { handler, of } = harness(new ScriptedSession());
    await handler.handle(scriptedMesh(20));
    const a = handler.handle(groom(1, [...Array(20).keys()]));
    await Promise.resolve();
    const b = handler.handle(groom(2, [0, 1, 2]));
    await Promise.all([a, b]);
    const aTubes = of('tube').filter((m) => m.jobId === 1);
    expect(aTubes.length).toBeLessThan(20);
    expect(of('done').find((d) => d.jobId === 1)?.cancelled).toBe(true);
    expect(of('done').find((d) => d.jobId === 2)?.cancelled).toBe(false);
    expect(of('tube').filter((m) => m.jobId === 2).map((m) => m.result.tube)).toEqual([0, 1, 2]);
  });

  it('cancel stops the job mid-way; a load stops it too', async () => {
    const { handler, of } = harness(new ScriptedSession());
    await handler.handle(scriptedMesh(20));
    const a = handler.handle(groom(1, [...Array(20).keys()]));
    await new Promise((r) => setImmediate(r));
    await handler.handle({ type: 'cancel', jobId: 1 });
    await a;
    expect(of('tube').length).toBeGreaterThan(0);
    expect(of('tube').length).toBeLessThan(20);
    expect(of('done')[0].cancelled).toBe(true);

    const c = handler.handle(groom(2, [...Array(20).keys()]));
    await new Promise((r) => setImmediate(r));
    await handler.handle(scriptedMesh(3));
    await c;
    expect(of('done').find((d) => d.jobId === 2)?.cancelled).toBe(true);
  });

  it('reports bad input as data and a dead core as fatal', async () => {
    const session = new ScriptedSession();
    const { handler, of } = harness(session);
    await handler.handle({ type: 'load', id: 7, source: { kind: 'file', name: 'x.obj', format: 'obj', bytes: new Uint8Array([1, 2, 3]) } });
    expect(of('error')[0]).toMatchObject({ id: 7, error: { code: 'parse-error' } });
    expect(of('error')[0].fatal).toBeUndefined();
    await handler.handle(groom(1, [0]));
    expect(of('error')[1]).toMatchObject({ id: 101, jobId: 1, error: { code: 'empty-mesh', tube: 0 } });

    await handler.handle(scriptedMesh(4));
    await handler.handle(groom(2, [0], { hairsPerTube: -1 }));
    expect(of('error')[2]).toMatchObject({ jobId: 2, error: { code: 'invalid-argument', tube: -1 } });

    session.abortOn = 2;
    await handler.handle(groom(3, [0, 2, 3]));
    expect(of('tube').filter((m) => m.jobId === 3).map((m) => m.result.tube)).toEqual([0]);
    expect(of('error')[3]).toMatchObject({ jobId: 3, fatal: true, error: { code: 'internal', tube: 2 } });
  });
});

// --- the real core -------------------------------------------------------------------------------------------------

describe('Handler on the wasm core', () => {
  let core: HairtubesCore;
  beforeAll(async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    core = await loadCoreNode();
  });

  /** The wasm memory's buffer right now (a heap view's buffer is the whole memory). */
  function heapBuffer(): ArrayBufferLike {
    const probe = new core.Pipeline();
    const buffer = probe.buffer('positions').buffer;
    probe.delete();
    return buffer;
  }

  it('loads a fixture with the mesh layers and grooms it tube by tube', async () => {
    const session = new CoreSession(core);
    const { handler, of } = harness(session);
    handler.ready(core.version());
    expect(of('ready')[0].params.hairsPerTube).toBeGreaterThan(0);
    await handler.handle({ type: 'load', id: 1, withMesh: true, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } });
    const loaded = of('loaded')[0].result;
    expect(loaded.tubeCount).toBe(8);
    expect(loaded.report.tubes.length).toBe(8);
    expect(loaded.mesh.meshPositions.length).toBeGreaterThan(0);
    expect(loaded.mesh.meshTriangles.length % 3).toBe(0);
    // The display normals come made (three.js's computeVertexNormals, byte for byte: viewer-geometry.test.ts).
    expect(loaded.mesh.meshNormals!.length).toBe(loaded.mesh.meshPositions.length);
    const [nx, ny, nz] = loaded.mesh.meshNormals!.subarray(0, 3);
    expect(Math.hypot(nx, ny, nz)).toBeCloseTo(1, 6);
    // And its bounding sphere, three's: every vertex within it, one on it.
    const [cx, cy, cz, radius] = loaded.mesh.meshSphere!;
    let farthest = 0;
    for (let i = 0; i < loaded.mesh.meshPositions.length; i += 3) {
      const p = loaded.mesh.meshPositions;
      farthest = Math.max(farthest, Math.hypot(p[i] - cx, p[i + 1] - cy, p[i + 2] - cz));
    }
    expect(farthest).toBeCloseTo(radius, 9);

    // Every run of a tube copies only that tube's layers: never the whole mesh's (O(tubes × mesh) a groom).
    const asked: Array<RunOptions['debug']> = [];
    const run = session.run.bind(session);
    session.run = (options?: RunOptions) => {
      asked.push(options?.debug);
      return run(options);
    };
    await handler.handle(groom(1, [1, 3, 5, 7], { hairsPerTube: 50 }));
    expect(asked.length).toBeGreaterThanOrEqual(4);
    for (const debug of asked) expect(debug === false || (Array.isArray(debug) && !debug.includes('meshPositions'))).toBe(true);
    const tubes = of('tube');
    expect(tubes.map((m) => m.result.tube)).toEqual([1, 3, 5, 7]);
    for (const { result } of tubes) {
      expect(result.stats.status).toBe('ok');
      expect(result.stats.id).toBe(result.tube);
      expect(result.stats.strands).toBe(50);
      const b = result.buffers!;
      expect(b.offsets.length).toBe(51);
      expect(b.positions.length / 3).toBe(b.offsets[50]);
      expect([...new Set(b.tube)]).toEqual([result.tube]);
      // The worker boxed the tube's positions (the viewer's bounds need no pass over them): the least and greatest,
      // by the core, the box boxOf finds in JS.
      expect(result.positionsBox).toEqual(boxOf(b.positions));
      const box = result.positionsBox!;
      for (let k = 0; k < 3; k++) {
        const axis = b.positions.filter((_, i) => i % 3 === k);
        expect(box[k]).toBe(axis.reduce((m, v) => Math.min(m, v), Infinity));
        expect(box[k + 3]).toBe(axis.reduce((m, v) => Math.max(m, v), -Infinity));
      }
      // The per-vertex layers are cut to the tube's window of clean vertices: its first to its last.
      const own = [...loaded.mesh.vertexTube.keys()].filter((v) => loaded.mesh.vertexTube[v] === result.tube);
      expect(result.debug!.vertexStart).toBe(own[0]);
      expect(result.debug!.field.length).toBe(own[own.length - 1] - own[0] + 1);
      for (const v of own) expect(Number.isNaN(result.debug!.field[v - own[0]])).toBe(false);
    }
    expect(of('done')[0].cancelled).toBe(false);
    session.dispose();
  });

  it('run({ debug: names, debugWindow }) copies only the named layers, the vertex layers over their window (scanned within the active tubes\' own vertices): the same values as the whole copy cut', () => {
    const session = new CoreSession(core);
    session.loadMesh(fixture('many_tubes.obj'), 'obj');
    session.setParams({ hairsPerTube: 20, geodesic: true });
    // One tube as a worker runs it, two apart (the window spans both), and every tube (the whole mesh scanned).
    for (const tubes of [[0], [4], [7], [2, 5], []]) {
      session.setActiveTubes(tubes);
      const whole = session.run({ debug: true });
      const cut = windowVertexLayers(whole.debug);
      const named = session.run({ debug: ['field', 'geodesic', 'segment', 'ringPoints'], debugWindow: true });
      expect(named.debugVertexStart).toBe(cut.vertexStart);
      expect(cut.field.length).toBeGreaterThan(0);
      expect(cut.geodesic.length).toBe(cut.field.length);
      // NaN-aware equality, element by element (the window keeps other tubes' NaN inside it).
      for (const name of ['field', 'geodesic', 'segment'] as const) expect([...named.debug[name]]).toEqual([...cut[name]]);
      expect([...named.debug.ringPoints]).toEqual([...whole.debug.ringPoints]);
      // Unnamed layers are not copied at all.
      expect(named.debug.meshPositions.length).toBe(0);
      expect(named.debug.meshTriangles.length).toBe(0);
      expect(named.debug.isolinePoints.length).toBe(0);
      expect(whole.debug.meshPositions.length).toBeGreaterThan(0);
      // Without the window the named vertex layers are whole.
      expect(session.run({ debug: ['field'] }).debug.field.length).toBe(whole.debug.field.length);
    }
    session.dispose();
  });

  it('re-sends debug layers only after their rings were rebuilt', async () => {
    const session = new CoreSession(core);
    const { handler, of } = harness(session);
    await handler.handle({ type: 'load', id: 1, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } });
    await handler.handle(groom(1, [0, 1], { hairsPerTube: 20, isolines: 24 }));
    const held = Object.fromEntries(of('tube').map((m) => [m.result.tube, m.debugVersion!]));
    expect(Object.values(held).every((v) => typeof v === 'string')).toBe(true);
    await handler.handle({ ...groom(2, [0, 1], { hairsPerTube: 25 }), debugVersions: held } as MainToWorker);
    expect(of('tube').filter((m) => m.jobId === 2).map((m) => m.result.debug)).toEqual([undefined, undefined]);
    await handler.handle({ ...groom(3, [0, 1], { isolines: 30 }), debugVersions: held } as MainToWorker);
    const third = of('tube').filter((m) => m.jobId === 3);
    expect(third.every((m) => m.result.debug !== undefined && m.debugVersion !== held[m.result.tube])).toBe(true);
    session.dispose();
  });

  it('transfers only exact copies, never the wasm heap (the core keeps working after the transfer)', async () => {
    const session = new CoreSession(core);
    const { handler, sent, of } = harness(session);
    await handler.handle({ type: 'load', id: 1, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } });
    await handler.handle(groom(1, [0, 1, 2, 3, 4, 5, 6, 7], { hairsPerTube: 40 }));
    await handler.handle(groom(2, [0, 1, 2, 3, 4, 5, 6, 7], { hairsPerTube: 41 }));
    const heap = heapBuffer();
    const transferred = sent.flatMap((s) => s.transfer as ArrayBuffer[]);
    expect(transferred.length).toBeGreaterThan(16);
    for (const buffer of transferred) {
      expect(buffer).not.toBe(heap);
      expect(buffer.byteLength).toBe(0); // detached by the clone: it was ours to give away
    }
    // every received array owns exactly its bytes
    for (const { result } of of('tube')) {
      for (const view of Object.values(result.buffers!)) expect(view.buffer.byteLength).toBe(view.byteLength);
    }
    expect(of('tube').filter((m) => m.jobId === 2).every((m) => m.result.stats.strands === 41)).toBe(true);
    session.dispose();
  });

  it('arrays handed back (recycle) carry the next groom of their tube: the same buffers, the same strands', async () => {
    const session = new CoreSession(core);
    const { handler, sent, of } = harness(session);
    const load: MainToWorker = { type: 'load', id: 1, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } };
    await handler.handle(load);
    await handler.handle(groom(1, [0, 1, 2], { hairsPerTube: 60, frizz: { amplitude: 0.1 } }));
    const first = of('tube').map((m) => m.result);
    // Tube 0 back whole; tube 1 with a positions array of the wrong type (left out) and its flags; tube 2 not at all.
    const wrong = new Uint32Array(first[1].buffers!.positions.length);
    await handler.handle({ type: 'recycle', tubes: [
      { tube: 0, buffers: first[0].buffers! },
      { tube: 1, buffers: { positions: wrong as unknown as Float32Array, flags: first[1].buffers!.flags } },
    ] });
    const given = { positions: first[0].buffers!.positions.buffer, flags1: first[1].buffers!.flags.buffer };
    const mark = sent.length;
    await handler.handle(groom(2, [0, 1, 2], { frizz: { amplitude: 0.2 } }));
    const second = sent.slice(mark).filter((s) => s.message.type === 'tube');
    expect(second.map((s) => (s.message as Extract<WorkerToMain, { type: 'tube' }>).result.tube)).toEqual([0, 1, 2]);
    expect(second[0].transfer).toContain(given.positions);  // the frizz rewrote positions: into the handed-back array
    expect(second[1].transfer).toContain(given.flags1);
    expect(second[1].transfer).not.toContain(wrong.buffer);
    expect(second[2].transfer).not.toContain(given.positions);

    // The same strands as a worker that was handed nothing.
    const fresh = new CoreSession(core);
    const plain = harness(fresh);
    await plain.handler.handle(load);
    await plain.handler.handle(groom(1, [0, 1, 2], { hairsPerTube: 60, frizz: { amplitude: 0.1 } }));
    await plain.handler.handle(groom(2, [0, 1, 2], { frizz: { amplitude: 0.2 } }));
    const expected = plain.of('tube').filter((m) => m.jobId === 2).map((m) => m.result);
    const got = second.map((s) => (s.message as Extract<WorkerToMain, { type: 'tube' }>).result);
    for (let k = 0; k < 3; k++) {
      for (const name of ['positions', 'flags', 'clump'] as const) expect(got[k].buffers![name], `${k} ${name}`).toEqual(expected[k].buffers![name]);
    }

    // Kept 20 s after the last hand-back, then dropped (an idle tab does not hold them).
    vi.useFakeTimers({ toFake: ['setTimeout', 'clearTimeout'] });
    try {
      const kept = got[1].buffers!;
      await handler.handle({ type: 'recycle', tubes: [{ tube: 1, buffers: kept }] });
      vi.advanceTimersByTime(20_001);
      const afterIdle = sent.length;
      await handler.handle(groom(4, [1], { frizz: { amplitude: 0.25 } }));
      expect(sent.slice(afterIdle).flatMap((s) => s.transfer)).not.toContain(kept.positions.buffer);
    } finally {
      vi.useRealTimers();
    }

    // A load forgets what was handed back: the next groom copies into fresh arrays.
    const again = got[0].buffers!;
    await handler.handle({ type: 'recycle', tubes: [{ tube: 0, buffers: again }] });
    await handler.handle(load);
    const afterLoad = sent.length;
    await handler.handle(groom(3, [0], { frizz: { amplitude: 0.3 } }));
    expect(sent.slice(afterLoad).flatMap((s) => s.transfer)).not.toContain(again.positions.buffer);
    session.dispose();
    fresh.dispose();
  });

  it('latest wins and cancel mid-job on the real core', async () => {
    const session = new CoreSession(core);
    const { handler, of } = harness(session);
    await handler.handle({ type: 'load', id: 1, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } });
    const all = [0, 1, 2, 3, 4, 5, 6, 7];
    const a = handler.handle(groom(1, all, { hairsPerTube: 30 }));
    await Promise.resolve();
    const b = handler.handle(groom(2, all, { hairsPerTube: 31 }));
    await Promise.all([a, b]);
    expect(of('tube').filter((m) => m.jobId === 1).length).toBeLessThan(8);
    expect(of('done').find((d) => d.jobId === 1)?.cancelled).toBe(true);
    const bTubes = of('tube').filter((m) => m.jobId === 2);
    expect(bTubes.map((m) => m.result.tube)).toEqual(all);
    expect(bTubes.every((m) => m.result.stats.strands === 31)).toBe(true);

    const c = handler.handle(groom(3, all, { hairsPerTube: 32 }));
    await new Promise((r) => setImmediate(r));
    await handler.handle({ type: 'cancel', jobId: 3 });
    await c;
    expect(of('tube').filter((m) => m.jobId === 3).length).toBeLessThan(8);
    expect(of('done').find((d) => d.jobId === 3)?.cancelled).toBe(true);
    session.dispose();
  });

  it('a bad file is an error and the previous mesh stays', async () => {
    const session = new CoreSession(core);
    const { handler, of } = harness(session);
    await handler.handle({ type: 'load', id: 1, source: { kind: 'file', name: 'many_tubes.obj', format: 'obj', bytes: fixture('many_tubes.obj') } });
    await handler.handle({ type: 'load', id: 2, source: { kind: 'file', name: 'garbage.obj', format: 'obj', bytes: fixture('garbage.obj') } });
    expect(of('error')[0]).toMatchObject({ id: 2, error: { code: 'parse-error' } });
    expect(of('error')[0].fatal).toBeUndefined();
    await handler.handle(groom(1, [0]));
    expect(of('tube')[0].result.stats.status).toBe('ok');
    session.dispose();
  });
});
