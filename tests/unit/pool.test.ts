// The worker pool (web/core/pool.ts) with in-process fake Workers: each fake runs the real handler (handler.ts)
// over a session — a scripted one, and the wasm core — and delivers messages as macrotasks,
// structured-cloned with their transfer lists, as postMessage does. Covers the fixed round-robin tube shares,
// latest wins, crash → fresh worker, bad input, and (on the wasm core) the CLI's checksum and warm restyles.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { HairtubesError } from '../../web/core/errors';
import type { GroomService, MeshSource } from '../../web/core/groomService';
import { Handler, type SessionLike } from '../../web/core/handler';
import { createGroomService, defaultWorkerCount } from '../../web/core/pool';
import type { GroomRequest, MainToWorker, WorkerLike } from '../../web/core/protocol';
import { CoreSession, type HairtubesCore } from '../../web/core/session';
import { ScriptedSession, scriptedMeshBytes } from './support/scriptedSession';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = process.env.HAIRTUBES_FIXTURES_DIR ?? here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));
const fileSource = (name: string, bytes: Uint8Array): MeshSource => ({ kind: 'file', name, format: 'obj', bytes });

// A scripted mesh for ScriptedSession (tests/unit/support/scriptedSession.ts): N tubes.
const scripted = (tubes: number) => fileSource('scripted.obj', scriptedMeshBytes(tubes));

// --- an in-process Worker ------------------------------------------------------------------------------------------

type Listener = (event: never) => void;

class FakeWorker implements WorkerLike {
  readonly received: MainToWorker[] = [];
  readonly transfers: Transferable[][] = [];
  terminated = false;
  /** Set when the fake "crashed": it posts nothing more. */
  hung = false;
  private readonly listeners = new Map<string, Listener[]>();
  readonly handler: Handler;

  constructor(readonly session: SessionLike, version = 'fake') {
    this.handler = new Handler(session, (message, transfer = []) => {
      if (this.hung) return;
      this.transfers.push(transfer);
      const copy = structuredClone(message, { transfer });
      setImmediate(() => this.emit('message', { data: copy }));
    });
    setImmediate(() => this.handler.ready(version));
  }

  postMessage(message: MainToWorker, transfer: Transferable[] = []): void {
    if (this.terminated) return;
    const copy = structuredClone(message, { transfer });
    setImmediate(() => {
      if (this.terminated || this.hung) return;
      this.received.push(copy);
      void this.handler.handle(copy);
    });
  }

  addEventListener(type: string, listener: Listener): void {
    this.listeners.set(type, [...(this.listeners.get(type) ?? []), listener]);
  }

  terminate(): void {
    this.terminated = true;
  }

  /** Crash the way a worker does: nothing more is posted, and an error event fires. */
  crash(message: string): void {
    this.hung = true;
    setImmediate(() => this.emit('error', { message }));
  }

  emit(type: string, event: unknown): void {
    if (this.terminated) return;
    for (const l of this.listeners.get(type) ?? []) (l as (e: unknown) => void)(event);
  }

  grooms(): GroomRequest[] {
    return this.received.filter((m): m is GroomRequest => m.type === 'groom');
  }
}

let services: GroomService[] = [];
afterEach(() => {
  for (const s of services) s.dispose();
  services = [];
  vi.unstubAllGlobals();
});

function pool(n: number, makeWorker: (index: number) => FakeWorker) {
  const workers: FakeWorker[] = [];
  const service = createGroomService({
    workers: n,
    workerFactory: () => {
      const w = makeWorker(workers.length);
      workers.push(w);
      return w;
    },
  });
  services.push(service);
  return { service, workers };
}

describe('pool size', () => {
  it('is min(hardwareConcurrency - 1, 4), at least 1', () => {
    for (const [cores, expected] of [[1, 1], [2, 1], [3, 2], [4, 3], [8, 4], [64, 4]]) {
      vi.stubGlobal('navigator', { hardwareConcurrency: cores });
      expect(defaultWorkerCount()).toBe(expected);
    }
  });
});

describe('GroomService over scripted workers', () => {
  it('loads into every worker (copies), grooms each tube on worker t mod n, merges in tube order', async () => {
    const { service, workers } = pool(3, () => new FakeWorker(new ScriptedSession()));
    expect(service.workerCount).toBe(3);
    const source = scripted(8);
    const loaded = await service.load(source);
    expect(loaded.tubeCount).toBe(8);
    expect(source.kind === 'file' && source.bytes.byteLength).toBeGreaterThan(0); // not transferred away
    for (const w of workers) expect(w.received.filter((m) => m.type === 'load').length).toBe(1);

    const seen: number[] = [];
    const progress: number[] = [];
    const { done } = service.groom({ hairsPerTube: 5 }, {
      onTube: (r) => seen.push(r.tube),
      onProgress: (p) => progress.push(p.done),
    });
    const result = await done;
    expect(result.cancelled).toBe(false);
    expect(result.crashes).toEqual([]);
    expect(result.tubes.map((t) => t.tube)).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    expect(seen.sort()).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    expect(Math.max(...progress)).toBe(8);
    expect(result.stats.totals).toMatchObject({ tubes: 8, groomed: 8, failed: 0, strands: 40, points: 160 });
    expect(result.buffers.offsets.length).toBe(41);
    expect(result.buffers.offsets[40]).toBe(160);
    expect([...result.buffers.tube].filter((_, i) => i % 5 === 0)).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    workers.forEach((w, i) => expect(w.grooms()[0].tubes).toEqual([0, 1, 2, 3, 4, 5, 6, 7].filter((t) => t % 3 === i)));

    // the same shares on the next restyle: each worker's caches stay its own
    await service.groom({ hairsPerTube: 6 }).done;
    workers.forEach((w, i) => expect(w.grooms()[1].tubes).toEqual(w.grooms()[0].tubes));
    expect(service.params()).toMatchObject({ hairsPerTube: 6, seed: 1 });
  });

  it('hands out debug layers once per version: a restyle carries strands only', async () => {
    const { service } = pool(2, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(4));
    const first = await service.groom({ hairsPerTube: 2 }).done;
    expect(first.tubes.every((t) => t.debug !== undefined)).toBe(true);
    const second = await service.groom({ hairsPerTube: 3 }).done;
    expect(second.tubes.every((t) => t.debug === undefined && t.buffers !== undefined)).toBe(true);
    await service.load(scripted(4));
    const third = await service.groom({}).done;
    expect(third.tubes.every((t) => t.debug !== undefined)).toBe(true);
  });

  it('gives up on a worker that keeps crashing, and says so', async () => {
    const errors = vi.spyOn(console, 'error').mockImplementation(() => {});
    const { service, workers } = pool(1, () => {
      const w = new FakeWorker(new ScriptedSession());
      w.crash('cannot compile');
      return w;
    });
    await expect(service.load(scripted(2))).rejects.toMatchObject({ code: 'internal' });
    expect(workers.length).toBe(3);
    const result = await service.groom({}).done;
    expect(result.tubes).toEqual([]);
    expect(errors).toHaveBeenCalled();
    errors.mockRestore();
  });

  it('latest wins: job A resolves cancelled, B completes, no tube of A arrives after B started', async () => {
    const { service } = pool(2, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(40));
    const log: string[] = [];
    const a = service.groom({ hairsPerTube: 2 }, { onTube: (r, job) => log.push(`${job}:${r.tube}`) });
    // let A get going for a few tubes
    await new Promise((r) => setImmediate(r));
    await new Promise((r) => setImmediate(r));
    await new Promise((r) => setImmediate(r));
    expect(log.length).toBeGreaterThan(0); // A had started streaming
    log.push('B');
    const b = service.groom({ hairsPerTube: 3 }, { onTube: (r, job) => log.push(`${job}:${r.tube}`) });
    const [ra, rb] = await Promise.all([a.done, b.done]);
    expect(ra.cancelled).toBe(true);
    expect(ra.tubes.length).toBeLessThan(40);
    expect(rb.cancelled).toBe(false);
    expect(rb.tubes.length).toBe(40);
    expect(rb.stats.totals.strands).toBe(120);
    const afterB = log.slice(log.indexOf('B') + 1);
    expect(afterB.every((e) => e.startsWith(`${b.jobId}:`))).toBe(true);
  });

  it('immediately superseded jobs never deliver a tube, and cancel() resolves the running job', async () => {
    const { service } = pool(2, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(10));
    const stale: number[] = [];
    const a = service.groom({ hairsPerTube: 2 }, { onTube: (r) => stale.push(r.tube) });
    const b = service.groom({ hairsPerTube: 3 });
    expect((await a.done).cancelled).toBe(true);
    expect((await b.done).cancelled).toBe(false);
    expect(stale).toEqual([]);

    const c = service.groom({ hairsPerTube: 4 });
    service.cancel();
    const rc = await c.done;
    expect(rc.cancelled).toBe(true);
    // caches warm, the pool still works
    expect((await service.groom({}).done).stats.totals.strands).toBe(40);
  });

  it('a crash (error event) replaces the worker, names the tube, keeps the mesh; the next groom succeeds', async () => {
    let crashed = false;
    const { service, workers } = pool(2, () => {
      const session: ScriptedSession = new ScriptedSession({
        onRun: (tube) => {
          if (tube === 3 && !crashed) {
            crashed = true;
            worker.crash('simulated worker crash');
            throw new Error('the worker is gone');
          }
        },
      });
      const worker = new FakeWorker(session);
      return worker;
    });
    await service.load(scripted(6));
    const result = await service.groom({ hairsPerTube: 2 }).done;
    expect(workers.length).toBe(3); // one replacement
    expect(workers[1].terminated).toBe(true);
    expect(result.cancelled).toBe(false);
    expect(result.crashes).toEqual([{ tube: 3, message: 'simulated worker crash' }]);
    expect(result.tubes.map((t) => [t.tube, t.stats.status])).toEqual([
      [0, 'ok'], [1, 'ok'], [2, 'ok'], [3, 'internal'], [4, 'ok'], [5, 'ok'],
    ]);
    expect(result.tubes[3].stats.message).toContain('tube 3');
    // the replacement reloaded the mesh before grooming the rest of the share
    expect(workers[2].received.map((m) => m.type)).toEqual(['load', 'groom']);
    expect((workers[2].received[1] as GroomRequest).tubes).toEqual([5]);

    const next = await service.groom({ hairsPerTube: 3 }).done;
    expect(next.crashes).toEqual([]);
    expect(next.stats.totals).toMatchObject({ groomed: 6, failed: 0, strands: 18 });
  });

  it('a wasm abort (fatal error reply) is a crash too', async () => {
    let aborted = false;
    const { service, workers } = pool(2, () => new FakeWorker(new ScriptedSession({
      onRun: (tube) => {
        if (tube === 2 && !aborted) {
          aborted = true;
          throw new Error('RuntimeError: Aborted(OOM)');
        }
      },
    })));
    await service.load(scripted(5));
    const result = await service.groom({}).done;
    expect(workers.length).toBe(3);
    expect(result.crashes).toHaveLength(1);
    expect(result.crashes[0].tube).toBe(2);
    expect(result.crashes[0].message).toContain('Aborted');
    expect(result.stats.totals.groomed).toBe(4);
    expect((await service.groom({}).done).stats.totals.groomed).toBe(5);
  });

  it('rejects bad params and a bad file; what was loaded and accepted stays', async () => {
    const { service } = pool(2, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(4));
    await service.groom({ hairsPerTube: 7 }).done;
    await expect(service.groom({ hairsPerTube: -3 }).done).rejects.toMatchObject({ code: 'invalid-argument' });
    await expect(service.load(fileSource('bad.obj', new Uint8Array([0, 1, 2])))).rejects.toBeInstanceOf(HairtubesError);
    const again = await service.groom({}).done;
    expect(again.stats.totals).toMatchObject({ tubes: 4, strands: 28 });
    expect(service.params().hairsPerTube).toBe(7);
  });

  it('a groom during a load waits for it and grooms the new mesh', async () => {
    const { service } = pool(3, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(2));
    const loading = service.load(scripted(7));
    const { done } = service.groom({});
    await loading;
    expect((await done).tubes.length).toBe(7);
  });
});

// --- the real core -------------------------------------------------------------------------------------------------

describe('GroomService over the wasm core', () => {
  async function realPool(n: number) {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    const cores: HairtubesCore[] = [];
    for (let i = 0; i < n + 1; i++) cores.push(await loadCoreNode());
    const made = pool(n, (i) => new FakeWorker(new CoreSession(cores[i]), cores[i].version()));
    return { ...made, cores };
  }

  it('merged per-tube results carry the checksum of one run over all tubes (the CLI\'s)', async () => {
    const { service, cores } = await realPool(3);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const params = { hairsPerTube: 120, seed: 7 };
    const result = await service.groom(params).done;

    const whole = new CoreSession(cores[3]);
    whole.loadMesh(bytes, 'obj');
    whole.setParams(params);
    const reference = whole.run({ debug: false });
    expect(result.stats.checksum).toBe(reference.stats.checksum);
    expect(result.stats.totals.strands).toBe(reference.stats.totals.strands);
    expect(result.stats.totals.points).toBe(reference.stats.totals.points);
    expect([...result.buffers.offsets]).toEqual([...reference.buffers.offsets]);
    expect([...result.buffers.tube]).toEqual([...reference.buffers.tube]);
    whole.dispose();
  });

  it('restyles never re-solve eigenvectors; transfer lists hold only copies', async () => {
    const { service, workers, cores } = await realPool(2);
    await service.load(fileSource('many_tubes.obj', fixture('many_tubes.obj')));
    const first = await service.groom({ hairsPerTube: 60 }).done;
    const solves = first.stats.counters.eigenSolves;
    const fields = first.stats.counters.fields;
    const restyled = await service.groom({ hairsPerTube: 80, seed: 3 }).done;
    expect(restyled.stats.totals.strands).toBe(8 * 80);
    expect(restyled.stats.counters.eigenSolves).toBe(solves);
    expect(restyled.stats.counters.fields).toBe(fields);
    expect(restyled.stats.counters.strands).toBeGreaterThan(first.stats.counters.strands);

    workers.forEach((w, i) => {
      const probe = new cores[i].Pipeline();
      const heap = probe.buffer('positions').buffer;
      probe.delete();
      const list = w.transfers.flat() as ArrayBuffer[];
      expect(list.length).toBeGreaterThan(0);
      for (const b of list) {
        expect(b).not.toBe(heap);
        expect(b.byteLength).toBe(0); // it was transferred (detached here), and the core kept working
      }
    });
  });

  it('a bad file rejects and the last good hair stays reproducible', async () => {
    const { service } = await realPool(2);
    await service.load(fileSource('many_tubes.obj', fixture('many_tubes.obj')));
    const good = await service.groom({ hairsPerTube: 50 }).done;
    await expect(service.load(fileSource('garbage.obj', fixture('garbage.obj')))).rejects.toMatchObject({ code: 'parse-error' });
    const again = await service.groom({}).done;
    expect(again.stats.checksum).toBe(good.stats.checksum);
  });
});

