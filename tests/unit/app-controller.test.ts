// The app's groom loop against an in-test GroomService: coalescing, latest wins, ready(), errors that keep work,
// crash splicing, and the automation stats record.
import { describe, expect, it } from 'vitest';
import type { GroomHandlers, GroomResult, GroomService, LoadResult, MeshSource, TubeResult } from '../../web/core/groomService';
import type { GroomParams, GroomParamsPatch, GroomStats, StrandBuffers, TubeStats, ValidationReport } from '../../web/core/session';
import { GroomController } from '../../web/app/state/controller';
import { AppState } from '../../web/app/state/state';
import { automationStats } from '../../web/app/state/buffers';
import { concatBuffers } from '../../web/core/strandBuffers';

function strand(tube: number, points = 3): StrandBuffers {
  const positions = new Float32Array(points * 3).map((_, i) => tube + i * 0.1);
  const t = new Float32Array(points).map((_, i) => i / (points - 1));
  return {
    positions, offsets: new Uint32Array([0, points]), tube: new Uint32Array([tube]), r: new Float32Array(1),
    theta: new Float32Array(1), flags: new Uint32Array(1), rootUV: new Float32Array(2), color: new Float32Array(3), clump: new Uint32Array(1),
    t, width: new Float32Array(points).fill(0.01),
  };
}

function tubeStats(id: number, status = 'ok', message?: string): TubeStats {
  return {
    id, status, message, class: 'open-both', vertices: 10, faces: 8, eigenvalues: [], field: 'harmonic',
    chosenEigenvector: -1, flipped: false, rings: 3, strands: status === 'ok' ? 1 : 0, points: status === 'ok' ? 3 : 0,
    warnings: [], strays: 0, subTubes: 0, ms: { operators: 1, field: 2, rings: 3, strands: 4, style: 0 }, diagnostics: null,
  };
}

/** A fake pool: `tubes` tubes, tube ids in `crash` crash, `bad` fail; resolves on a microtask chain. */
class FakeService implements GroomService {
  readonly workerCount = 1;
  grooms: GroomParamsPatch[] = [];
  loads = 0;
  crash = new Set<number>();
  bad = new Set<number>();
  private job = 0;
  private current: { jobId: number; resolve: (r: GroomResult) => void; partial: GroomResult } | null = null;
  constructor(public tubes = 2) {}

  async load(source: MeshSource): Promise<LoadResult> {
    if (source.kind === 'file' && new TextDecoder().decode(source.bytes) === 'bad') throw new Error('parse-error: line 1');
    this.loads++;
    const report: ValidationReport = { clean: {} as ValidationReport['clean'], tubes: [] };
    return {
      name: source.name, tubeCount: this.tubes, report,
      mesh: { meshPositions: new Float32Array(9), meshTriangles: new Uint32Array([0, 1, 2]), meshEdges: new Uint32Array(0), vertexTube: new Uint32Array(3) },
    };
  }

  groom(params: GroomParamsPatch, handlers?: GroomHandlers): { jobId: number; done: Promise<GroomResult> } {
    this.grooms.push(params);
    const jobId = ++this.job;
    if (this.current) this.current.resolve({ ...this.current.partial, cancelled: true });
    const tubes: TubeResult[] = [];
    const crashes: GroomResult['crashes'] = [];
    for (let id = 0; id < this.tubes; id++) {
      if (this.crash.has(id)) { crashes.push({ tube: id, message: 'RuntimeError: unreachable' }); tubes.push({ tube: id, stats: tubeStats(id, 'internal', 'worker crashed') }); continue; }
      if (this.bad.has(id)) { tubes.push({ tube: id, stats: tubeStats(id, 'no-valid-field', 'no field passes') }); continue; }
      tubes.push({ tube: id, stats: tubeStats(id), buffers: strand(id + jobId * 100) });
    }
    const buffers = concatBuffers(tubes.flatMap((t) => (t.buffers ? [t.buffers] : [])));
    const stats: GroomStats = {
      tubes: tubes.map((t) => t.stats),
      totals: { tubes: this.tubes, groomed: tubes.filter((t) => t.buffers).length, failed: tubes.filter((t) => !t.buffers).length,
        strands: buffers.offsets.length - 1, points: buffers.positions.length / 3,
        ms: { load: 0, operators: 0, field: 0, rings: 0, strands: 0, style: 0, buffers: 0.5, run: 1 } },
      checksum: `fnv1a32:${jobId.toString(16).padStart(8, '0')}`,
      counters: { loads: 1, operators: 0, eigenSolves: 0, fields: 0, rings: 0, strands: 0, styles: 0, buffers: 0 },
    };
    const result: GroomResult = { jobId, cancelled: false, tubes, stats, buffers, crashes };
    const done = new Promise<GroomResult>((resolve) => {
      this.current = { jobId, resolve, partial: result };
      setTimeout(() => {
        for (const t of tubes) handlers?.onTube?.(t, jobId);
        if (this.current?.jobId === jobId) this.current = null;
        resolve(result);
      }, 50);
    });
    return { jobId, done };
  }

  cancel(): void {
    if (this.current) { this.current.resolve({ ...this.current.partial, cancelled: true }); this.current = null; }
  }

  params(): GroomParams { return new AppState().params; }
  dispose(): void {}
}

const objSource = (text = 'v 0 0 0'): MeshSource => ({ kind: 'file', name: 'a.obj', format: 'obj', bytes: new TextEncoder().encode(text) });

describe('GroomController', () => {
  it('coalesces a burst of changes into one groom and resolves ready() with stats', async () => {
    const service = new FakeService();
    const state = new AppState();
    const c = new GroomController(service, state);
    await c.load(objSource());
    for (let i = 0; i < 10; i++) { state.params.hairsPerTube = 100 + i; void c.requestGroom(); }
    const stats = await c.ready();
    expect(service.grooms).toHaveLength(1);
    expect(service.grooms[0].hairsPerTube).toBe(109);
    expect(stats).toMatchObject({ tubes: 2, groomedTubes: 2, strands: 2, points: 6, errors: [] });
    expect(stats!.ms).toMatchObject({ operators: 2, field: 4, rings: 6, strands: 8, buffers: 0.5 });
    expect(stats!.ms.wall).toBeGreaterThanOrEqual(0);
    expect(stats!.checksum).toBe('fnv1a32:00000001');
  });

  it('latest wins: a change during a groom supersedes it; ready() waits for the last one', async () => {
    const service = new FakeService();
    const state = new AppState();
    const c = new GroomController(service, state);
    await c.load(objSource());
    const first = c.requestGroom();
    await new Promise((r) => setTimeout(r, 110)); // first groom started
    state.params.seed = 42;
    const second = c.requestGroom();
    const [a, b] = await Promise.all([first, second]);
    expect(service.grooms.length).toBe(2);
    expect(a!.checksum).toBe('fnv1a32:00000002');
    expect(b).toBe(a);
    expect(c.last!.result.jobId).toBe(2);
  });

  it('a failed load keeps the previous mesh and hair', async () => {
    const service = new FakeService();
    const c = new GroomController(service, new AppState());
    await c.load(objSource());
    await c.requestGroom();
    const before = c.last;
    const loaded = c.loaded;
    await expect(c.load(objSource('bad'))).rejects.toThrow(/parse-error/);
    expect(c.loaded).toBe(loaded);
    expect(c.last).toBe(before);
  });

  it('lists failed tubes as errors and keeps a crashed tube\'s previous hair', async () => {
    const service = new FakeService(3);
    const c = new GroomController(service, new AppState());
    const errors: string[] = [];
    c.error.add((e) => errors.push(e.message));
    await c.load(objSource());
    await c.requestGroom();
    service.crash.add(1);
    service.bad.add(2);
    const stats = await c.requestGroom();
    expect(stats!.errors.map((e) => [e.tube, e.code])).toEqual([[1, 'internal'], [2, 'no-valid-field']]);
    expect(errors.some((m) => m.includes('tube 1'))).toBe(true);
    // displayed: new tube 0, previous tube 1 (from job 1: tube id 1 + 100), nothing for tube 2
    const shown = c.last!.buffers;
    expect(shown.offsets.length - 1).toBe(2);
    expect(shown.tube[0]).toBe(200);
    expect(shown.tube[1]).toBe(101);
  });

  it('cancel leaves the last hair and settles ready()', async () => {
    const service = new FakeService();
    const c = new GroomController(service, new AppState());
    await c.load(objSource());
    await c.requestGroom();
    const last = c.last;
    const pending = c.requestGroom();
    await new Promise((r) => setTimeout(r, 105));
    c.cancel();
    const stats = await pending;
    expect(c.last).toBe(last);
    expect(stats).toBe(last!.stats);
  });

  it('a groom superseded by a new mesh is not a cancel: only the user\'s Cancel says so', async () => {
    const service = new FakeService();
    const c = new GroomController(service, new AppState());
    let cancelled = 0;
    c.groomCancelled.add(() => cancelled++);
    await c.load(objSource());
    const first = c.requestGroom();
    await new Promise((r) => setTimeout(r, 105)); // the sample's groom is running
    expect(c.running).not.toBeNull();
    await c.load(objSource('v 1 1 1'));
    await first;
    expect(cancelled).toBe(0);
    const second = c.requestGroom();
    await new Promise((r) => setTimeout(r, 105));
    c.cancel();
    await second;
    expect(cancelled).toBe(1);
  });

  it('ready() without a mesh resolves null', async () => {
    const c = new GroomController(new FakeService(), new AppState());
    expect(await c.requestGroom()).toBeNull();
    expect(await c.ready()).toBeNull();
  });
});

describe('automation stats', () => {
  it('adds crashes not already listed', () => {
    const result = {
      jobId: 1, cancelled: false, tubes: [], buffers: strand(0), crashes: [{ tube: 5, message: 'boom' }],
      stats: { tubes: [tubeStats(0)], totals: { tubes: 6, groomed: 1, failed: 0, strands: 1, points: 3, ms: { load: 0, operators: 0, field: 0, rings: 0, strands: 0, style: 0, buffers: 2, run: 0 } }, checksum: 'fnv1a32:deadbeef', counters: {} as GroomStats['counters'] },
    } as GroomResult;
    const s = automationStats(result, 12);
    expect(s.errors).toEqual([{ tube: 5, code: 'worker-crash', message: 'boom' }]);
    expect(s.ms.wall).toBe(12);
    expect(s.ms.buffers).toBe(2);
  });
});
