// The worker pool (web/core/pool.ts) with in-process fake Workers: each fake runs the real handler (handler.ts)
// over a session — a scripted one, and the wasm core — and delivers messages as macrotasks,
// structured-cloned with their transfer lists, as postMessage does. Covers the fixed tube shares split by cost,
// latest wins, crash → fresh worker (an error event, a fatal reply, a thread that ends silently, the watchdog, a
// real wasm abort), Cancel replacing a stuck worker, bad input, and (on the wasm core) the CLI's checksum, the same
// checksum for 1 and 3 workers on an uneven groom, and warm restyles.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { HairtubesError } from '../../web/core/errors';
import type { GroomService, MeshSource } from '../../web/core/groomService';
import { Handler, type SessionLike } from '../../web/core/handler';
import { createGroomService, defaultWorkerCount, splitByCost, tubeCost, type PoolOptions } from '../../web/core/pool';
import type { GroomRequest, MainToWorker, WorkerLike } from '../../web/core/protocol';
import { CoreSession, type HairtubesCore } from '../../web/core/session';
import { STRAND_STRAY } from '../../web/io/strandData';
import { ScriptedSession, scriptedMeshBytes } from './support/scriptedSession';
import { cylindersObj } from './support/tubeObj';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = process.env.HAIRTUBES_FIXTURES_DIR ?? here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));
const fileSource = (name: string, bytes: Uint8Array): MeshSource => ({ kind: 'file', name, format: 'obj', bytes });

// A scripted mesh for ScriptedSession (tests/unit/support/scriptedSession.ts): N tubes.
const scripted = (tubes: number, vertices?: number[]) => fileSource('scripted.obj', scriptedMeshBytes(tubes, vertices));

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

function pool(n: number, makeWorker: (index: number, name: string) => FakeWorker, options: PoolOptions = {}) {
  const workers: FakeWorker[] = [];
  const service = createGroomService({
    workers: n,
    workerFactory: (name) => {
      const w = makeWorker(workers.length, name);
      workers.push(w);
      return w;
    },
    ...options,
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

describe('tube shares by cost', () => {
  it('splitByCost: biggest first onto the least-loaded worker; equal costs are t mod n', () => {
    // 10 → w0; 8 → w1; 1 → w1 (9); 1 → w1 (10); 1 → w0 (tie 10/10, lower index; 11); 1 → w1 (11)
    expect(splitByCost([10, 1, 1, 1, 1, 8], 2)).toEqual([[0, 3], [1, 2, 4, 5]]);
    expect(splitByCost([5, 5, 5, 5, 5, 5, 5], 3)).toEqual([[0, 3, 6], [1, 4], [2, 5]]);
    expect(splitByCost([3, 2], 4)).toEqual([[0], [1], [], []]);
    expect(splitByCost([], 2)).toEqual([[], []]);
  });

  it('tubeCost is vertices + hairs × points per strand', () => {
    // (isolines − 1) × upsample + 1 = 31 × 2 + 1 = 63 points, 100 hairs
    expect(tubeCost({ vertices: 500 }, { hairsPerTube: 100, isolines: 32, upsample: 2 })).toBe(500 + 6300);
    // "auto" isolines count as 32
    expect(tubeCost({ vertices: 10 }, { hairsPerTube: 2, isolines: 'auto', upsample: 1 })).toBe(10 + 64);
    expect(tubeCost(undefined, {})).toBe(0);
  });

  it('the pool splits an uneven mesh by cost and keeps the split across restyles until the next load', async () => {
    const { service, workers } = pool(2, () => new FakeWorker(new ScriptedSession()));
    // Costs: vertices + 1 hair × 32 points ("auto" isolines): tube 0 about as big as the other five together.
    await service.load(scripted(6, [10000, 2000, 2000, 2000, 2000, 2000]));
    const result = await service.groom({ hairsPerTube: 1 }).done;
    expect(result.tubes.map((t) => t.stats.status)).toEqual(Array(6).fill('ok'));
    expect(workers.map((w) => w.grooms()[0].tubes)).toEqual([[0], [1, 2, 3, 4, 5]]);
    expect(service.workers!().map((w) => w.tubes)).toEqual([[0], [1, 2, 3, 4, 5]]);
    // A restyle keeps the same shares (warm caches), even one that would change the costs.
    await service.groom({ hairsPerTube: 500 }).done;
    expect(workers.map((w) => w.grooms()[1].tubes)).toEqual([[0], [1, 2, 3, 4, 5]]);
    // A new mesh gets a new split.
    await service.load(scripted(4, [10, 10, 10, 90]));
    await service.groom({ hairsPerTube: 1 }).done;
    expect(workers.map((w) => w.grooms()[2].tubes)).toEqual([[3], [0, 1, 2]]);
  });
});

describe('worker faults', () => {
  /** A fake Web Locks: the pool's watchLock, and a way to end a worker's "thread". */
  function fakeLocks() {
    const waiting = new Map<string, () => void>();
    return {
      watchLock: (name: string, onGone: () => void) => { waiting.set(name, onGone); },
      end(name: string) { const gone = waiting.get(name); waiting.delete(name); gone?.(); },
      watched: () => [...waiting.keys()],
    };
  }

  it('a worker whose thread ends silently mid-groom (its life lock freed) is replaced, and the tube it was on is named', async () => {
    const locks = fakeLocks();
    let ended = false;
    const names: string[] = [];
    const { service, workers } = pool(2, (_, name) => {
      names.push(name);
      const session: ScriptedSession = new ScriptedSession({
        onRun: (tube) => {
          if (tube === 3 && !ended) {
            ended = true;
            worker.hung = true; // the thread is gone: nothing more is posted, and no error event fires
            setImmediate(() => locks.end(name));
          }
        },
      });
      const worker: FakeWorker = new FakeWorker(session);
      setImmediate(() => worker.emit('message', { data: { type: 'alive', lock: name } }));
      return worker;
    }, { watchLock: locks.watchLock, watchdog: { baseMs: 60000 } });
    await service.load(scripted(6));
    const result = await service.groom({ hairsPerTube: 2 }).done;
    expect(workers.length).toBe(3);
    expect(workers[1].terminated).toBe(true);
    expect(result.crashes).toEqual([{ tube: 3, message: 'the worker stopped without a word (its thread ended)' }]);
    expect(result.tubes.map((t) => t.stats.status)).toEqual(['ok', 'ok', 'ok', 'internal', 'ok', 'ok']);
    expect(service.workers!().map((w) => w.replacements)).toEqual([0, 1]);
    // Each worker's lock has its own name; the replacement's is watched too.
    expect(new Set(names).size).toBe(3);
    expect(locks.watched()).toEqual([names[0], names[2]]);
    expect((await service.groom({ hairsPerTube: 3 }).done).stats.totals).toMatchObject({ groomed: 6, failed: 0 });
  });

  it('the watchdog replaces a worker that never answers, names the tube, and the rest of its share is groomed', async () => {
    let hung = false;
    const { service, workers } = pool(2, () => {
      const session: ScriptedSession = new ScriptedSession({
        onRun: (tube) => {
          if (tube === 2 && !hung) {
            hung = true;
            worker.hung = true; // stuck: no reply, no error, no exit
          }
        },
      });
      const worker: FakeWorker = new FakeWorker(session);
      return worker;
    }, { watchLock: null, watchdog: { baseMs: 40, msPerVertex: 0, msPerPoint: 0, msPerByte: 0 } });
    await service.load(scripted(6));
    const result = await service.groom({ hairsPerTube: 2 }).done;
    expect(workers.length).toBe(3);
    expect(workers[0].terminated).toBe(true);
    expect(result.crashes).toHaveLength(1);
    expect(result.crashes[0].tube).toBe(2);
    expect(result.crashes[0].message).toBe('no answer for 0.0 s on tube 2 (watchdog); the worker was replaced');
    expect(result.tubes.map((t) => t.stats.status)).toEqual(['ok', 'ok', 'internal', 'ok', 'ok', 'ok']);
    expect(result.tubes[2].stats.message).toContain('tube 2');
    // A healthy pool idles without the watchdog firing.
    await new Promise((r) => setTimeout(r, 120));
    expect(workers.length).toBe(3);
    expect((await service.groom({ hairsPerTube: 3 }).done).crashes).toEqual([]);
    expect(workers.length).toBe(3);
  });

  it('the watchdog allowance grows with the tube: vertices and hairs × points', async () => {
    // The same hang as above, with 1 ms per vertex on a 300-vertex tube: the allowance is 40 + 300 (+ the next tube).
    let hungAt = 0;
    let hung = false;
    const { service } = pool(1, () => {
      const session: ScriptedSession = new ScriptedSession({
        onRun: (tube) => {
          if (tube === 0 && !hung) {
            hung = true;
            hungAt = performance.now();
            worker.hung = true;
          }
        },
      });
      const worker: FakeWorker = new FakeWorker(session);
      return worker;
    }, { watchLock: null, watchdog: { baseMs: 40, msPerVertex: 1, msPerPoint: 0, msPerByte: 0 } });
    await service.load(scripted(2, [300, 5]));
    const result = await service.groom({ hairsPerTube: 2 }).done;
    expect(result.crashes[0]).toMatchObject({ tube: 0 });
    expect(result.crashes[0].message).toBe('no answer for 0.3 s on tube 0 (watchdog); the worker was replaced');
    expect(performance.now() - hungAt).toBeGreaterThanOrEqual(330);
  });

  it('debugAbortOnTube: a fatal abort on that tube, once; bad tubes are refused', async () => {
    const { service, workers } = pool(2, () => new FakeWorker(new ScriptedSession()));
    await service.load(scripted(5));
    expect(() => service.debugAbortOnTube!(5)).toThrow('debug.abortOnTube: tube must be an integer in [0, 5) (the loaded mesh\'s tubes) or null, got 5');
    expect(() => service.debugAbortOnTube!(1.5)).toThrow(HairtubesError);
    expect(() => service.debugAbortOnTube!(-1)).toThrow(HairtubesError);
    service.debugAbortOnTube!(3);
    const result = await service.groom({}).done;
    expect(result.crashes).toEqual([{ tube: 3, message: 'Error: RuntimeError: unreachable' }]);
    expect(workers.length).toBe(3);
    // Only the worker whose share holds tube 3 was told.
    expect(workers.map((w) => w.grooms()[0]?.abortOnTube)).toEqual([undefined, 3, undefined]);
    // Disarmed after it fired.
    expect((await service.groom({ hairsPerTube: 4 }).done).crashes).toEqual([]);
    service.debugAbortOnTube!(1);
    service.debugAbortOnTube!(null);
    expect((await service.groom({ hairsPerTube: 5 }).done).crashes).toEqual([]);
  });

  it('Cancel replaces a worker stuck inside one tube, so the next groom is not held back', async () => {
    let stuck = false;
    const { service, workers } = pool(2, () => {
      const session: ScriptedSession = new ScriptedSession({
        onRun: (tube) => {
          if (tube === 1 && !stuck) {
            stuck = true;
            worker.hung = true; // inside a long tube: it would answer only much later
          }
        },
      });
      const worker: FakeWorker = new FakeWorker(session);
      return worker;
    }, { watchLock: null, cancelReplaceMs: 0 });
    await service.load(scripted(4));
    const job = service.groom({ hairsPerTube: 2 });
    await vi.waitFor(() => expect(service.workers!()[1].busyTube).toBe(1));
    service.cancel();
    expect((await job.done).cancelled).toBe(true);
    expect(workers.length).toBe(3);
    expect(workers[1].terminated).toBe(true);
    expect(service.workers!().map((w) => w.replacements)).toEqual([0, 1]);
    const next = await service.groom({ hairsPerTube: 3 }).done;
    expect(next.crashes).toEqual([]);
    expect(next.stats.totals).toMatchObject({ groomed: 4, strands: 12 });
  });
});

// --- the real core -------------------------------------------------------------------------------------------------

describe('GroomService over the wasm core', () => {
  async function realPool(n: number, options: PoolOptions = {}) {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    const cores: HairtubesCore[] = [];
    for (let i = 0; i < n + 1; i++) cores.push(await loadCoreNode());
    const made = pool(n, (i) => new FakeWorker(new CoreSession(cores[i]), cores[i].version()), options);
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

  it('an uneven groom has the same checksum on 1 and on 3 workers (and a real abort on a named tube is a crash)', async () => {
    // One big tube, a middle one, six small: the cost split is far from round robin.
    const obj = cylindersObj([
      { around: 48, along: 120, radius: 0.3, length: 3 },
      { around: 8, along: 10, origin: [1, 0, 0] }, { around: 10, along: 12, origin: [1.5, 0, 0] },
      { around: 24, along: 40, radius: 0.2, length: 2, origin: [2, 0, 0] },
      { around: 8, along: 14, origin: [2.5, 0, 0] }, { around: 12, along: 10, origin: [3, 0, 0] },
      { around: 8, along: 10, origin: [3.5, 0, 0] }, { around: 9, along: 16, origin: [4, 0, 0] },
    ]);
    const source = fileSource('uneven.obj', new TextEncoder().encode(obj));
    const params = { hairsPerTube: 40, seed: 11, isolines: 12 };
    const one = await realPool(1);
    await one.service.load(source);
    const single = await one.service.groom(params).done;
    const three = await realPool(3);
    await three.service.load(source);
    const split = await three.service.groom(params).done;
    expect(single.stats.totals).toMatchObject({ tubes: 8, groomed: 8, failed: 0 });
    // Costs (vertices + 40 hairs × 12 points): 6288, 568, 610, 1464, 600, 612, 568, 633. Biggest first onto the
    // least loaded: 0 → w0; 3 → w1; 7, 5, 2 → w2; 4 → w1; 1 → w2; 6 → w1.
    expect(three.service.workers!().map((w) => w.tubes)).toEqual([[0], [3, 4, 6], [1, 2, 5, 7]]);
    expect(split.stats.checksum).toBe(single.stats.checksum);
    expect([...split.buffers.offsets]).toEqual([...single.buffers.offsets]);

    // The core aborts for real on tube 3 (worker 1): replaced, tube 3 named, the other tubes' hair unchanged.
    three.service.debugAbortOnTube!(3);
    const aborted = await three.service.groom({ ...params, seed: 12 }).done;
    expect(aborted.crashes).toHaveLength(1);
    expect(aborted.crashes[0].tube).toBe(3);
    expect(aborted.crashes[0].message).toMatch(/^RuntimeError: Aborted\(/);
    expect(aborted.tubes.map((t) => t.stats.status)).toEqual(['ok', 'ok', 'ok', 'internal', 'ok', 'ok', 'ok', 'ok']);
    expect(three.workers.length).toBe(4);
    const again = await three.service.groom({ ...params, seed: 12 }).done;
    expect(again.crashes).toEqual([]);
    const reference = await one.service.groom({ ...params, seed: 12 }).done;
    expect(again.stats.checksum).toBe(reference.stats.checksum);
  }, 60000);

  it('a style restyle sends positions and labels only: the held t, width and per-strand arrays come back, equal to a full groom', async () => {
    const { service, cores } = await realPool(2);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const first = await service.groom({ hairsPerTube: 60, seed: 5 }).done;
    const frizzed = await service.groom({ frizz: { amplitude: 0.2 } as never }).done;
    // What the workers posted: the styled arrays alone (no debug layers, no t, width or per-strand arrays).
    const b = frizzed.buffers;
    expect(frizzed.transferBytes).toBe(b.positions.byteLength + b.flags.byteLength + b.clump.byteLength);
    expect(first.transferBytes).toBeGreaterThan(2 * (frizzed.transferBytes ?? 0));
    // Each tube's t and per-strand arrays are the pool's views of the first merge, not arrays from a worker.
    for (const r of frizzed.tubes) {
      expect(r.buffers?.t.buffer).toBe(first.buffers.t.buffer);
      expect(r.buffers?.r.buffer).toBe(first.buffers.r.buffer);
      expect(r.buffers?.positions.buffer).not.toBe(first.buffers.positions.buffer);
    }
    // The same objects as the first merge (no copy), and the same values as a fresh one-session groom.
    expect(frizzed.buffers.offsets).toBe(first.buffers.offsets);
    expect(frizzed.buffers.tube).toBe(first.buffers.tube);
    expect(frizzed.buffers.t).toBe(first.buffers.t);
    const whole = new CoreSession(cores[2]);
    whole.loadMesh(bytes, 'obj');
    whole.setParams({ hairsPerTube: 60, seed: 5, frizz: { ...whole.params().frizz, amplitude: 0.2 } });
    const reference = whole.run({ debug: false });
    expect(frizzed.stats.checksum).toBe(reference.stats.checksum);
    // positions: merged and hashed as the tubes arrived (the layout is the first merge's)
    for (const name of ['positions', 'offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width', 'flags'] as const) {
      expect(Buffer.from(frizzed.buffers[name].buffer, frizzed.buffers[name].byteOffset, frizzed.buffers[name].byteLength)
        .equals(Buffer.from(reference.buffers[name].buffer, reference.buffers[name].byteOffset, reference.buffers[name].byteLength)), name).toBe(true);
    }
    // Strays that change length rewrite t and width on the strays only: the workers send those strands' (a patch
    // over the held version), which the merge writes over the held arrays.
    const strayBits = (flags: Uint32Array) => [...flags.keys()].filter((s) => flags[s] & STRAND_STRAY);
    const patchBytes = (b: typeof first.buffers, strands: number[]) => strands.reduce((n, s) => n + 4 + 8 * (b.offsets[s + 1] - b.offsets[s]), 0);
    const styledBytes = (b: typeof first.buffers) => b.positions.byteLength + b.flags.byteLength + b.clump.byteLength;
    const strays = await service.groom({ strays: { percent: 10, length: 0.5 } as never }).done;
    expect(strays.buffers.t).not.toBe(first.buffers.t);
    expect(strays.buffers.offsets).toBe(first.buffers.offsets);
    whole.setParams({ strays: { ...whole.params().strays, percent: 10, length: 0.5 } });
    const withStrays = whole.run({ debug: false });
    expect(Buffer.from(strays.buffers.t.buffer, strays.buffers.t.byteOffset, strays.buffers.t.byteLength)
      .equals(Buffer.from(withStrays.buffers.t.buffer, withStrays.buffers.t.byteOffset, withStrays.buffers.t.byteLength))).toBe(true);
    expect([...strays.buffers.width]).toEqual([...withStrays.buffers.width]);
    expect(strays.stats.checksum).toBe(withStrays.stats.checksum);
    const chosen = strayBits(strays.buffers.flags);
    expect(chosen.length).toBe(Math.round(0.1 * 60) * 8);
    expect(strays.transferBytes).toBe(styledBytes(strays.buffers) + patchBytes(strays.buffers, chosen));
    // Each tube's t and width are views of the merge, the patch written in (not the held arrays they started as).
    for (const r of strays.tubes) {
      expect(r.timesPatch).toBeUndefined();
      expect(r.buffers?.t.buffer).toBe(strays.buffers.t.buffer);
    }
    // Another frizz with the same strays: the same strands again (their t follows the frizz).
    const refrizzed = await service.groom({ frizz: { amplitude: 0.3 } as never }).done;
    whole.setParams({ frizz: { ...whole.params().frizz, amplitude: 0.3 } });
    const refrizzedWhole = whole.run({ debug: false });
    expect([...refrizzed.buffers.t]).toEqual([...refrizzedWhole.buffers.t]);
    expect([...refrizzed.buffers.width]).toEqual([...refrizzedWhole.buffers.width]);
    expect(refrizzed.transferBytes).toBe(styledBytes(refrizzed.buffers) + patchBytes(refrizzed.buffers, chosen));
    // Strays off again: t goes back to the strands' own on the strands that were strays (a random drag found it
    // held the strays' t).
    const plainAgain = await service.groom({ strays: { percent: 0, length: 0.5 } as never }).done;
    whole.setParams({ strays: { ...whole.params().strays, percent: 0 } });
    const plainWhole = whole.run({ debug: false });
    expect([...plainAgain.buffers.t]).toEqual([...plainWhole.buffers.t]);
    expect([...plainAgain.buffers.width]).toEqual([...plainWhole.buffers.width]);
    expect(strayBits(plainAgain.buffers.flags)).toEqual([]);
    expect(plainAgain.transferBytes).toBe(styledBytes(plainAgain.buffers) + patchBytes(plainAgain.buffers, chosen));
    // New strands (hairs per tube) resend everything.
    const more = await service.groom({ hairsPerTube: 70 }).done;
    expect(more.buffers.offsets).not.toBe(first.buffers.offsets);
    expect(more.stats.totals.strands).toBe(8 * 70);
    whole.setParams({ hairsPerTube: 70 });
    expect(more.stats.checksum).toBe(whole.run({ debug: false }).stats.checksum);
    whole.dispose();
  }, 60000);

  it('a times patch that does not fit its tube fails that tube by name; the others groom, and the next groom is exact', async () => {
    const { service, workers, cores } = await realPool(1);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const params = { hairsPerTube: 60, seed: 5, strays: { percent: 10, length: 0.5 } };
    await service.groom(params as never).done;
    // The worker's patch for tube 2 loses a point on its way.
    const emit = workers[0].emit.bind(workers[0]);
    let broken = 0;
    workers[0].emit = (type: string, event: unknown) => {
      const data = (event as { data?: { type?: string; result?: { tube: number }; timesPatch?: { t: Float32Array } } }).data;
      if (data?.type === 'tube' && data.result?.tube === 2 && data.timesPatch) {
        data.timesPatch.t = data.timesPatch.t.subarray(1);
        broken++;
      }
      emit(type, event);
    };
    const frizzed = await service.groom({ frizz: { amplitude: 0.2 } } as never).done;
    expect(broken).toBe(1);
    expect(frizzed.tubes.map((t) => t.stats.status)).toEqual(['ok', 'ok', 'internal', 'ok', 'ok', 'ok', 'ok', 'ok']);
    expect(frizzed.tubes[2].stats.message).toMatch(/^tube 2: its t and width patch does not fit its strands \(\d+ t and \d+ widths for \d+ points\); groom again$/);
    workers[0].emit = emit;
    const again = await service.groom({ frizz: { amplitude: 0.25 } } as never).done;
    const whole = new CoreSession(cores[1]);
    whole.loadMesh(bytes, 'obj');
    whole.setParams({ ...params, frizz: { ...whole.params().frizz, amplitude: 0.25 } } as never);
    const want = whole.run({ debug: false });
    expect(again.stats.checksum).toBe(want.stats.checksum);
    expect([...again.buffers.t]).toEqual([...want.buffers.t]);
    expect([...again.buffers.width]).toEqual([...want.buffers.width]);
    whole.dispose();
  }, 60000);

  it('recycle hands each tube\'s posted arrays back to the worker that posted them; the next grooms copy into them and stay exact', async () => {
    const { service, workers, cores } = await realPool(2);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const first = await service.groom({ hairsPerTube: 60, seed: 5 }).done;
    const frizzed = await service.groom({ frizz: { amplitude: 0.2 } as never }).done;
    service.recycle!(first.tubes);
    for (const r of first.tubes) expect(r.buffers!.positions.length, `tube ${r.tube}`).toBe(0);  // transferred away
    // The frizzed tubes' t and per-strand arrays are the pool's views of the first merge: they stay.
    service.recycle!(frizzed.tubes);
    for (const r of frizzed.tubes) {
      expect(r.buffers!.positions.length).toBe(0);
      expect(r.buffers!.t.length).toBeGreaterThan(0);
    }
    expect(frizzed.buffers.t.length).toBe(frizzed.stats.totals.points);
    await new Promise((resolve) => setImmediate(resolve));
    const given = new Set<ArrayBufferLike>();
    for (const w of workers) {
      const groomed = new Set(w.grooms().flatMap((g) => g.tubes));
      for (const m of w.received) {
        if (m.type !== 'recycle') continue;
        for (const entry of m.tubes) {
          expect(groomed.has(entry.tube), `tube ${entry.tube} went back to the worker that groomed it`).toBe(true);
          for (const a of Object.values(entry.buffers)) given.add(a.buffer);
        }
      }
    }
    expect(given.size).toBeGreaterThan(0);
    const mark = workers.map((w) => w.transfers.length);
    const again = await service.groom({ frizz: { amplitude: 0.3 } as never }).done;
    const posted = workers.flatMap((w, k) => w.transfers.slice(mark[k]).flat());
    expect(posted.some((b) => given.has(b as ArrayBuffer))).toBe(true);
    const whole = new CoreSession(cores[2]);
    whole.loadMesh(bytes, 'obj');
    whole.setParams({ hairsPerTube: 60, seed: 5, frizz: { ...whole.params().frizz, amplitude: 0.3 } });
    expect(again.stats.checksum).toBe(whole.run({ debug: false }).stats.checksum);
    whole.dispose();
  }, 60000);

  it('merged arrays handed back are written into by the next merge, unless 20 s went by first', async () => {
    const { service } = await realPool(1);
    await service.load(fileSource('many_tubes.obj', fixture('many_tubes.obj')));
    let shown = await service.groom({ hairsPerTube: 60 }).done;
    const restyle = async (amplitude: number) => {
      const before = shown;
      shown = await service.groom({ frizz: { amplitude } } as never).done;
      return before;
    };
    const first = await restyle(0.1);
    service.recycle!(first.tubes, first.buffers);
    const handed = first.buffers.positions.buffer;
    await restyle(0.2);
    expect(shown.buffers.positions.buffer, 'the early merge wrote into it').toBe(handed);
    const second = await restyle(0.3);
    vi.useFakeTimers({ toFake: ['setTimeout', 'clearTimeout'] });
    try {
      service.recycle!(second.tubes, second.buffers);
      vi.advanceTimersByTime(20_001);
    } finally {
      vi.useRealTimers();
    }
    await restyle(0.4);
    expect(shown.buffers.positions.buffer).not.toBe(second.buffers.positions.buffer);
  }, 60000);

  it('a preview sends every tube\'s descriptions first (the words of a full groom), then the exact groom, held groups intact', async () => {
    const { service, cores } = await realPool(2);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const params = { hairsPerTube: 60, seed: 5, clump: { count: 4, strength: 0.5 }, strays: { percent: 10, length: 0.4 } };
    const first = await service.groom(params as never).done;
    const previews: Array<{ tubes: Uint32Array[]; transferBytes: number }> = [];
    const tubesBeforePreview: number[] = [];
    const restyle = { frizz: { amplitude: 0.2, frequency: 6 }, strays: { percent: 5, length: 0.4 } };
    const styled = await service.groom(restyle as never, {
      onPreview: (p) => previews.push(p),
      onTube: (r) => { if (previews.length === 0) tubesBeforePreview.push(r.tube); },
    }, { preview: true }).done;
    expect(previews).toHaveLength(1);
    expect(styled.preview?.transferBytes).toBe(previews[0].transferBytes);
    // One worker's exact tubes may come before the other finished describing; never all of them.
    expect(tubesBeforePreview.length).toBeLessThan(8);
    // Every tube's words are those of a full groom of the same params in one session.
    const whole = new CoreSession(cores[2]);
    whole.loadMesh(bytes, 'obj');
    whole.setParams({ ...params, ...restyle } as never);
    const reference = whole.run({ debug: false });
    expect(previews[0].tubes).toHaveLength(8);
    for (let tube = 0; tube < 8; tube++) {
      const want = whole.expansionWords(tube);
      expect(want.length).toBeGreaterThan(0);
      expect(Buffer.from(previews[0].tubes[tube].buffer).equals(Buffer.from(want.buffer, want.byteOffset, want.byteLength)), `tube ${tube}`).toBe(true);
    }
    // The exact groom after it: the full groom's strands, and the held per-strand arrays still the first merge's.
    expect(styled.stats.checksum).toBe(reference.stats.checksum);
    expect([...styled.buffers.t]).toEqual([...reference.buffers.t]);
    expect(styled.buffers.offsets).toBe(first.buffers.offsets);
    // Without the option: no preview, nothing sent for one.
    let called = false;
    const plain = await service.groom({ frizz: { amplitude: 0.1, frequency: 6 } } as never, { onPreview: () => { called = true; } }).done;
    expect(called).toBe(false);
    expect(plain.preview).toBeUndefined();
    whole.setParams({ frizz: { amplitude: 0.1, frequency: 6 } } as never);
    expect(plain.stats.checksum).toBe(whole.run({ debug: false }).stats.checksum);
    whole.dispose();
  }, 60000);

  it('held groups, the early merge and recycling under a random drag, previews or not: every finished groom equals a one-session groom of its params, and stays so while the next ones reuse the arrays of the groom before it', async () => {
    await randomDrag(2, 'many_tubes.obj', {});
  }, 120000);

  it('the same drag over one tube split in parts over three workers (its part counts changing with the hairs)', async () => {
    // 40 hairs are two parts of ≥ 15, 50 and 60 three: the shares are made again as the drag changes the hairs.
    await randomDrag(3, 'tube_bent_tapered.obj', { minPartStrands: 15 }, (service) => {
      const parts = service.workers!().flatMap((w) => w.parts ?? []);
      expect(parts.length).toBeGreaterThanOrEqual(2);
      splitSeen++;
    });
    expect(splitSeen).toBeGreaterThan(20);
  }, 120000);
  let splitSeen = 0;

  async function randomDrag(workers: number, file: string, options: PoolOptions, check: (service: GroomService) => void = () => {}) {
    const { service, cores } = await realPool(workers, options);
    // As the controller does: when a groom is done, the one before it (was on screen) is handed back. The one on
    // screen must keep its exact bytes while later grooms write into what was handed back.
    type Done = Awaited<ReturnType<typeof service.groom>['done']>;
    let onScreen: { result: Done; bytes: Map<string, Buffer> } | null = null;
    const handedBack = new Set<ArrayBufferLike>();
    let reused = 0;  // merged arrays written into handed-back ones
    const NAMES = ['positions', 'offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width', 'flags', 'clump'] as const;
    const bytesOf = (a: Float32Array | Uint32Array) => Buffer.from(a.buffer, a.byteOffset, a.byteLength);
    function shown(result: Done) {
      if (onScreen) {
        for (const name of NAMES) expect(bytesOf(onScreen.result.buffers[name]).equals(onScreen.bytes.get(name)!), `the groom on screen kept its ${name}`).toBe(true);
        service.recycle!(onScreen.result.tubes, onScreen.result.buffers);
        for (const name of NAMES) handedBack.add(onScreen.result.buffers[name].buffer);
      }
      for (const name of NAMES) if (handedBack.has(result.buffers[name].buffer)) reused++;
      onScreen = { result, bytes: new Map(NAMES.map((n) => [n, Buffer.from(bytesOf(result.buffers[n]))])) };
    }
    const bytes = fixture(file);
    await service.load(fileSource(file, bytes));
    const reference = new CoreSession(cores[workers]);
    reference.loadMesh(bytes, 'obj');
    let params: Record<string, unknown> = {};
    let compared = 0;
    for (const start of [12345, 777, 4242]) await drag(start);
    reference.dispose();
    expect(reused).toBeGreaterThan(20);

    async function drag(start: number) {
      let seed = start;
      const random = () => ((seed = (seed * 1103515245 + 12345) & 0x7fffffff) / 0x7fffffff);
      // Slider values a drag passes through: style changes (held groups kept), stray length (t resent), hairs (all).
      const patches = [
        () => ({ frizz: { amplitude: Math.round(random() * 20) / 100 } }),
        () => ({ clump: { count: 1 + Math.floor(random() * 6), strength: 0.5 } }),
        () => ({ strays: { percent: Math.floor(random() * 8), length: random() < 0.5 ? 0 : 0.4 } }),
        () => ({ hairsPerTube: 40 + 10 * Math.floor(random() * 3) }),
        // New strands of the same layout (previewed as such), and back.
        () => ({ density: { keys: [[0, 0.1 + Math.floor(random() * 3) * 0.3], [1, 1]], interp: 'linear' }, seed: 3 + Math.floor(random() * 2) }),
      ];
      params = { ...params, hairsPerTube: 50, seed: 3 };
      const first = await service.groom(params).done;
      expect(first.cancelled).toBe(false);
      shown(first);
      for (let step = 0; step < 14; step++) {
        const patch = patches[Math.floor(random() * patches.length)]();
        params = { ...params, ...patch };
        // Half the steps are previewed first (the page's restyles): descriptions, then the exact groom.
        const job = service.groom(patch as never, {}, { preview: random() < 0.5 });
        // Now and then the next value arrives before this one finished (the drag supersedes it), or the job is a
        // drag's step (its preview only) and the release grooms the same value.
        const kind = random();
        if (kind < 0.15) {
          await job.done;  // (the job above ran already: this one is a step of the same value, then its release)
          await service.groom(patch as never, {}, { preview: true, previewOnly: true }).done;
          await compare(await service.groom(patch as never, {}, { preview: true }).done);
        } else if (kind < 0.3) {
          const step = service.groom(patch as never, { onPreview: () => service.cancel() }, { preview: true });
          expect((await step.done).cancelled).toBe(true);
          await compare(await service.groom(patch as never, {}, { preview: random() < 0.5 }).done);
        } else if (kind < 0.55) {
          const next = patches[0]();
          params = { ...params, ...next };
          const later = service.groom(next as never, {}, { preview: random() < 0.5 });
          expect((await job.done).cancelled).toBe(true);
          await compare(await later.done);
        } else {
          await compare(await job.done);
        }
      }
      expect(compared).toBeGreaterThanOrEqual(14);
      compared = 0;
    }

    async function compare(result: Awaited<ReturnType<typeof service.groom>['done']>) {
      expect(result.cancelled).toBe(false);
      const full = { ...reference.params(), ...params } as Record<string, unknown>;
      for (const key of ['frizz', 'clump', 'strays'] as const) full[key] = { ...(reference.params()[key] as object), ...(params[key] as object ?? {}) };
      reference.setParams(full);
      const want = reference.run({ debug: false });
      expect(result.stats.checksum).toBe(want.stats.checksum);
      for (const name of ['positions', 'offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width', 'flags', 'clump'] as const) {
        const a = result.buffers[name];
        const b = want.buffers[name];
        expect(Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength)), name).toBe(true);
      }
      compared++;
      check(service);
      shown(result);
    }
  }

  it('new strands previewed by a job cancelled before its exact half are still sent by the next groom of the same params', async () => {
    // A density drag: the job of the last value rebuilds the strands in its preview and is superseded (or its exact
    // half cancelled) before any exact tube; the release grooms that value again, whose strands are then current in
    // the workers' cores. Its t, width and per-strand arrays must be the new strands', not the held ones of the hair
    // before the drag.
    const { service, cores } = await realPool(2);
    const bytes = fixture('many_tubes.obj');
    await service.load(fileSource('many_tubes.obj', bytes));
    const base = { hairsPerTube: 60, strays: { percent: 4, length: 0.3 }, frizz: { amplitude: 0.1 } };
    const before = await service.groom(base).done;
    service.recycle!(before.tubes, before.buffers);
    const dragged = { density: { keys: [[0, 0.2], [1, 1]], interp: 'linear' } };
    await new Promise<void>((resolve) => {
      const job = service.groom(dragged as never, { onPreview: () => { service.cancel(); resolve(); } }, { preview: true });
      void job.done.then((r) => expect(r.cancelled).toBe(true));
    });
    // And a drag step proper (previewOnly): described, then done, cancelled, with no tube results.
    const other = { density: { keys: [[0, 0.5], [1, 1]], interp: 'linear' } };
    let described = 0;
    const step = await service.groom(other as never, { onPreview: (p) => { described = p.tubes.filter((w) => w.length > 0).length; } }, { preview: true, previewOnly: true }).done;
    expect(step.cancelled).toBe(true);
    expect(step.tubes).toEqual([]);
    expect(described).toBe(8);
    await new Promise<void>((resolve) => {
      void service.groom(dragged as never, { onPreview: () => resolve() }, { preview: true, previewOnly: true }).done;
    });
    const released = await service.groom(dragged as never, {}, { preview: true }).done;
    expect(released.cancelled).toBe(false);
    const reference = new CoreSession(cores[2]);
    reference.loadMesh(bytes, 'obj');
    reference.setParams({ ...base, ...dragged } as never);
    const want = reference.run({ debug: false });
    expect(released.stats.checksum).toBe(want.stats.checksum);
    for (const name of ['positions', 'offsets', 'tube', 'r', 'theta', 'rootUV', 'color', 't', 'width', 'flags', 'clump'] as const) {
      const a = released.buffers[name], b = want.buffers[name];
      expect(Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength)), name).toBe(true);
    }
    reference.dispose();
  }, 60000);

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


describe('huge tubes split over workers (tubeParts.ts)', () => {
  async function realPool(n: number, options: PoolOptions = {}) {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    const cores: HairtubesCore[] = [];
    for (let i = 0; i < n + 1; i++) cores.push(await loadCoreNode());  // one more for a worker replaced
    return { ...pool(n, (i) => new FakeWorker(new CoreSession(cores[i]), cores[i].version()), options), cores };
  }
  const bytesOf = (a: Float32Array | Uint32Array) => Buffer.from(a.buffer, a.byteOffset, a.byteLength);
  function expectSame(got: Awaited<ReturnType<GroomService['groom']>['done']>, want: typeof got, label: string) {
    expect(got.cancelled, label).toBe(false);
    expect(got.stats.checksum, label).toBe(want.stats.checksum);
    expect(got.stats.totals, label).toMatchObject({ strands: want.stats.totals.strands, points: want.stats.totals.points, failed: want.stats.totals.failed });
    for (const name of ['positions', 'offsets', 'tube', 'r', 'theta', 'flags', 'rootUV', 'color', 'clump', 't', 'width'] as const) {
      expect(bytesOf(got.buffers[name]).equals(bytesOf(want.buffers[name])), `${label}: ${name}`).toBe(true);
    }
    expect(got.tubes.map((t) => [t.stats.status, t.stats.strands, t.stats.points, t.stats.strays]), label)
      .toEqual(want.tubes.map((t) => [t.stats.status, t.stats.strands, t.stats.points, t.stats.strays]));
    expect(got.tubes.map((t) => t.positionsBox), label).toEqual(want.tubes.map((t) => t.positionsBox));
  }

  it('a one-tube groom on 3 workers is a part on each, byte for byte the one-worker groom, through restyles, fracture and a preview', async () => {
    const source = fileSource('tube_bent_tapered.obj', fixture('tube_bent_tapered.obj'));
    const three = await realPool(3, { minPartStrands: 100 });
    const one = await realPool(1, { minPartStrands: 100 });
    await three.service.load(source);
    await one.service.load(source);
    const d = three.service.params();
    const steps: Array<[string, Record<string, unknown>]> = [
      ['cold', { hairsPerTube: 700, seed: 4 }],
      ['clump, frizz, strays that change length', { clump: { ...d.clump, count: 7, strength: 0.6 }, frizz: { ...d.frizz, amplitude: 0.25 }, strays: { ...d.strays, percent: 8, length: 0.5 } }],
      ['frizz', { frizz: { ...d.frizz, amplitude: 0.4 } }],
      ['density', { density: { keys: [[0, 1], [1, 0.3]], interp: 'linear' } }],
      ['hairs', { hairsPerTube: 650 }],
      ['fracture', { fracture: { ...d.fracture, enabled: true, cells: 5 } }],
      ['strays off', { strays: { ...d.strays, percent: 0 } }],
      ['frizz again', { frizz: { ...d.frizz, amplitude: 0.35 } }],
    ];
    let solves = -1;
    let before: Awaited<ReturnType<GroomService['groom']>['done']> | null = null;
    for (const [label, patch] of steps) {
      const got = await three.service.groom(patch as never).done;
      const want = await one.service.groom(patch as never).done;
      expectSame(got, want, label);
      if (label === 'frizz') {
        // Strays that change length: each part's t and width go out as a patch over its held ones (the strays').
        const b = got.buffers;
        const strays = [...b.flags.keys()].filter((s) => b.flags[s] & STRAND_STRAY);
        expect(strays.length).toBeGreaterThan(0);
        const patch = strays.reduce((n, s) => n + 4 + 8 * (b.offsets[s + 1] - b.offsets[s]), 0);
        expect(got.transferBytes).toBe(b.positions.byteLength + b.flags.byteLength + b.clump.byteLength + patch);
      }
      if (label === 'frizz again') {
        // Each part's held t, width and per-strand arrays stay with the pool: the workers posted the styled arrays
        // alone, and the merge kept the last one's arrays (no copy).
        const b = got.buffers;
        expect(got.transferBytes).toBe(b.positions.byteLength + b.flags.byteLength + b.clump.byteLength);
        expect(b.t).toBe(before!.buffers.t);
        expect(b.r).toBe(before!.buffers.r);
        expect(got.tubes[0].buffers!.t.buffer).toBe(before!.buffers.t.buffer);  // the part's held slices, joined as a view
      }
      before = got;
      if (label === 'cold') {
        expect(three.service.workers!().map((w) => w.parts)).toEqual([0, 1, 2].map((index) => [{ tube: 0, index, of: 3 }]));
        expect(got.tubes[0].debug?.ringPoints.length).toBeGreaterThan(0);  // the first part's layers
        solves = got.stats.counters.eigenSolves;
      } else {
        expect(got.stats.counters.eigenSolves, label).toBe(solves);  // no restyle re-solves, in any worker
      }
    }
    // A preview: the tube's descriptions (from its first part's worker) are a whole groom's; then the exact hair.
    let previewed: Uint32Array[] = [];
    const got = await three.service.groom({ frizz: { ...d.frizz, amplitude: 0.1 } } as never, { onPreview: (p) => { previewed = p.tubes; } }, { preview: true }).done;
    const want = await one.service.groom({ frizz: { ...d.frizz, amplitude: 0.1 } } as never, {}, { expansion: true }).done;
    expectSame(got, want, 'previewed');
    expect(previewed).toHaveLength(1);
    expect([...previewed[0]]).toEqual([...want.tubes[0].expansion!]);
    // Asked with the exact hair (GroomOptions.expansion), the description is the first part's, of the whole tube.
    const described = await three.service.groom({ seed: 5 }, {}, { expansion: true }).done;
    const describedOne = await one.service.groom({ seed: 5 }, {}, { expansion: true }).done;
    expectSame(described, describedOne, 'described');
    expect([...described.tubes[0].expansion!]).toEqual([...describedOne.tubes[0].expansion!]);
  }, 120000);

  it('two tubes on five workers are two parts each, the fifth idle; a crash in a part names its tube once; the next groom is exact', async () => {
    const obj = cylindersObj([
      { around: 16, along: 30, radius: 0.3, length: 3 },
      { around: 10, along: 12, origin: [1.5, 0, 0] },
    ]);
    const source = fileSource('two.obj', new TextEncoder().encode(obj));
    const five = await realPool(5, { minPartStrands: 50 });
    const one = await realPool(1, { minPartStrands: 50 });
    await five.service.load(source);
    await one.service.load(source);
    const d = five.service.params();
    // Too few hairs for two parts of 50: whole tubes.
    const few = { hairsPerTube: 99, isolines: 12, seed: 2 };
    expectSame(await five.service.groom(few).done, await one.service.groom(few).done, 'no split');
    expect(five.service.workers!().flatMap((w) => w.parts ?? [])).toEqual([]);
    // Enough hairs: the part counts change, so the shares are made again (the whole tubes where they were).
    const patch = { hairsPerTube: 400, clump: { ...d.clump, count: 4, strength: 0.5 }, strays: { ...d.strays, percent: 6, length: 0.3 } };
    expectSame(await five.service.groom(patch as never).done, await one.service.groom(patch as never).done, 'split');
    expect(five.service.workers!().map((w) => [w.tubes, w.parts])).toEqual([
      [[0], [{ tube: 0, index: 0, of: 2 }]], [[1], [{ tube: 1, index: 0, of: 2 }]],
      [[0], [{ tube: 0, index: 1, of: 2 }]], [[1], [{ tube: 1, index: 1, of: 2 }]], [[], []],
    ]);
    // The core aborts for real in the worker of tube 0's first part: the tube is named once, the other grooms.
    five.service.debugAbortOnTube!(0);
    const aborted = await five.service.groom({ seed: 9 }).done;
    expect(aborted.crashes.map((c) => c.tube)).toEqual([0]);
    expect(aborted.tubes.map((t) => t.stats.status)).toEqual(['internal', 'ok']);
    const want = await one.service.groom({ seed: 9 }).done;
    expect(aborted.tubes[1].stats.strands).toBe(want.tubes[1].stats.strands);
    const again = await five.service.groom({ seed: 9 }).done;
    expect(again.crashes).toEqual([]);
    expectSame(again, want, 'after the crash');
  }, 120000);
});
