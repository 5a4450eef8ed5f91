// The app's groom loop against an in-test GroomService: coalescing, latest wins, ready(), errors that keep work,
// crash splicing, and the automation stats record.
import { describe, expect, it } from 'vitest';
import type { GroomResult, MeshSource } from '../../web/core/groomService';
import type { GroomStats } from '../../web/core/session';
import { GroomController } from '../../web/app/state/controller';
import { AppState } from '../../web/app/state/state';
import { automationStats } from '../../web/app/state/buffers';
import { FakeService, strand, tubeStats } from './support/fakeGroomService';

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

  it('asks a preview for a style-only change of the hair on screen, and a groom asked meanwhile waits until it is up', async () => {
    const service = new FakeService();
    const state = new AppState();
    const c = new GroomController(service, state);
    const settled: number[] = [];
    // A screen that takes 200 ms to show a preview.
    c.previewReady.add(({ preview }) => {
      setTimeout(() => {
        settled.push(preview.jobId);
        c.previewSettled(preview.jobId, { ms: 30, describedMs: 10, transferBytes: 0, strands: 1, points: 3, uploadBytes: 0, gpuMs: 5, on: 'cpu', firstStrands: 1 });
      }, 200);
    });
    await c.load(objSource());
    await c.requestGroom();  // nothing on screen yet: no preview
    expect(service.previews).toEqual([false]);
    service.exactMs = 400;  // the exact half of a groom outlasts its preview
    state.params.frizz = { ...state.params.frizz, amplitude: 0.3 };
    const restyled = c.requestGroom();
    await new Promise((r) => setTimeout(r, 115));  // the restyle started at ~100 ms; its preview is up at ~310
    expect(service.previews).toEqual([false, true]);
    state.params.frizz = { ...state.params.frizz, amplitude: 0.4 };
    void c.requestGroom();
    await new Promise((r) => setTimeout(r, 120));  // its timeout fired at ~215: it waits for the preview
    expect(service.grooms).toHaveLength(2);
    expect(c.running?.jobId).toBe(2);
    await new Promise((r) => setTimeout(r, 120));  // the preview is up: the waiting groom started, superseding job 2
    expect(settled[0]).toBe(2);
    expect(service.grooms).toHaveLength(3);
    const stats = await restyled;
    expect(c.last!.result.jobId).toBe(3);
    expect(stats!.display.preview).toMatchObject({ on: 'cpu', points: 3 });
    expect(stats!.display.path).toBe('cpu');
    // Other strands (hairs per tube): no preview.
    state.params.hairsPerTube = 77;
    await c.requestGroom();
    expect(service.previews.at(-1)).toBe(false);
    expect(c.last!.stats.display.preview).toBeNull();
  });

  it('previews new strands of the same layout with every t summed again, as lines and as ribbons', async () => {
    const service = new FakeService();
    const state = new AppState();
    const c = new GroomController(service, state);
    const asked: string[] = [];
    c.previewReady.add(({ preview, times }) => {
      asked.push(times);
      c.previewSettled(preview.jobId, null);
    });
    state.setDisplay({ mode: 'fast' });  // the lines (the default is the shaded ribbons)
    state.params.strays = { ...state.params.strays, percent: 0 };  // the app's default strays change length
    await c.load(objSource());
    await c.requestGroom();
    state.params.density = { keys: [[0, 0.4], [1, 1]], interp: 'linear' };
    await c.requestGroom();
    state.params.frizz = { ...state.params.frizz, amplitude: 0.2 };
    await c.requestGroom();
    state.params.strays = { ...state.params.strays, percent: 4, length: 0.5 };
    await c.requestGroom();
    state.params.clump = { ...state.params.clump, count: 3 };  // the hair on screen has strays that change length
    await c.requestGroom();
    expect(service.previews).toEqual([false, true, true, true, true]);
    expect(asked).toEqual(['all', 'kept', 'kept', 'strays']);
    state.setDisplay({ mode: 'shaded' });
    state.params.jitter = 0.1;
    await c.requestGroom();
    expect(service.previews.at(-1)).toBe(true);  // the ribbons take the new strands' widths from the descriptions
    expect(asked.at(-1)).toBe('all');
    state.params.frizz = { ...state.params.frizz, amplitude: 0.3 };
    await c.requestGroom();
    expect(service.previews.at(-1)).toBe(true);
    expect(asked.at(-1)).toBe('strays');
  });

  it('a drag (live changes) shows previews only; its release grooms exactly', async () => {
    const service = new FakeService();
    service.exactMs = 300;  // the exact half outlasts the preview (10 ms in)
    const state = new AppState();
    state.setDisplay({ mode: 'fast' });
    const c = new GroomController(service, state);
    const shown: number[] = [];
    c.previewReady.add(({ preview }) => { shown.push(preview.jobId); c.previewSettled(preview.jobId, { ms: 12, describedMs: 10, transferBytes: 0, strands: 1, points: 3, uploadBytes: 0, gpuMs: 1, on: 'cpu', firstStrands: 1 }); });
    const done: number[] = [];
    c.groomDone.add((d) => done.push(d.result.jobId));
    await c.load(objSource());
    await c.requestGroom();
    const before = c.last!;
    // Three drag steps: each previewed, its exact half dropped once the preview is up; the hair before stays `last`.
    for (const amplitude of [0.1, 0.2, 0.3]) {
      state.params.frizz = { ...state.params.frizz, amplitude };
      await c.requestGroom({ live: true });
      expect(c.livePreviewHeld).toBe(true);
    }
    expect(shown).toEqual([2, 3, 4]);
    expect(service.previewOnly).toEqual([false, true, true, true]);  // the steps asked no exact strands
    expect(done).toEqual([1]);
    expect(c.last).toBe(before);
    // The release: the same value, not live: previewed again, then the exact hair.
    await c.requestGroom();
    expect(done).toEqual([1, 5]);
    expect(c.livePreviewHeld).toBe(false);
    expect(c.last!.params.frizz.amplitude).toBe(0.3);
    expect(service.previewOnly.at(-1)).toBe(false);
    // A live change that cannot be previewed (other strands) grooms exactly, as before.
    state.params.hairsPerTube = 33;
    await c.requestGroom({ live: true });
    expect(done).toEqual([1, 5, 6]);
    expect(c.livePreviewHeld).toBe(false);
    // Live and not live in one frame: exact.
    state.params.frizz = { ...state.params.frizz, amplitude: 0.4 };
    void c.requestGroom({ live: true });
    await c.requestGroom();
    expect(done).toEqual([1, 5, 6, 7]);
  });

  it('a drag step whose preview the screen could not show grooms exactly at once', async () => {
    const service = new FakeService();
    const state = new AppState();
    state.setDisplay({ mode: 'fast' });
    const c = new GroomController(service, state);
    c.previewReady.add(({ preview }) => c.previewSettled(preview.jobId, null));  // e.g. a context that lost WebGL
    const done: number[] = [];
    c.groomDone.add((d) => done.push(d.result.jobId));
    await c.load(objSource());
    await c.requestGroom();
    state.params.frizz = { ...state.params.frizz, amplitude: 0.25 };
    await c.requestGroom({ live: true });
    expect(service.previewOnly).toEqual([false, true, false]);
    expect(done).toEqual([1, 3]);
    expect(c.livePreviewHeld).toBe(false);
    expect(c.last!.params.frizz.amplitude).toBe(0.25);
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

  it('hands the groom before the one on screen back to the service (recycle), after a crash splice read it; pinned buffers when unpinned', async () => {
    const service = new FakeService(2);
    const c = new GroomController(service, new AppState());
    await c.load(objSource());
    await c.requestGroom();
    const first = c.last!;
    expect(service.recycled).toEqual([]);
    service.crash.add(1);
    await c.requestGroom();
    // Its tube results, then (nothing pins them) its merged buffers.
    expect(service.recycled).toHaveLength(2);
    expect(service.recycled[0]).toBe(first.result.tubes);
    expect(service.recycledMerged).toEqual([undefined, first.buffers]);
    expect(first.result.tubes[1].buffers!.tube.length).toBe(0);  // gone to the workers...
    expect(c.last!.buffers.tube[1]).toBe(101);  // ...after the splice copied tube 1's previous hair

    // The hair on screen (or an export) pins its buffers: a newer groom hands back its tubes at once, its merged
    // buffers only when the last pin goes, and never the current groom's.
    const second = c.last!;
    const screen = c.pin(second.buffers);
    const exporting = c.pin(second.buffers);
    await c.requestGroom();
    expect(service.recycled[2]).toBe(second.result.tubes);
    expect(service.recycledMerged.slice(2)).toEqual([undefined]);
    screen();
    expect(service.recycledMerged).toHaveLength(3);
    exporting();
    exporting();  // a second release does nothing
    expect(service.recycledMerged.slice(3)).toEqual([second.buffers]);
    const current = c.last!;
    c.pin(current.buffers)();
    expect(service.recycledMerged).toHaveLength(4);  // `last` is never handed back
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
      stats: { tubes: [tubeStats(0)], totals: { tubes: 6, groomed: 1, failed: 0, strands: 1, points: 3, ms: { load: 0, operators: 0, field: 0, rings: 0, strands: 0, style: 0, segments: 0, buffers: 2, run: 0 } }, checksum: 'fnv1a32:deadbeef', counters: {} as GroomStats['counters'] },
    } as GroomResult;
    const s = automationStats(result, 12);
    expect(s.errors).toEqual([{ tube: 5, code: 'worker-crash', message: 'boom' }]);
    expect(s.ms.wall).toBe(12);
    expect(s.ms.buffers).toBe(2);
  });
});
