// The app's rooms wired as main.ts wires them, without the browser: the MeshDocument (every open path), the
// actions and window.hairtubes built from them, the groom's screen wiring and the real banners (on a fake DOM),
// over an in-test GroomService. What a new user meets first: ready() at startup, banners when the mesh changes.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { MeshDocument } from '../../web/app/document/meshDocument';
import { EducationMode, STEPS } from '../../web/app/education/education';
import { AppLink } from '../../web/app/link/appLink';
import type { LinkState } from '../../web/app/link/linkSchema';
import { createMeshStore } from '../../web/app/link/meshStore';
import { createActions } from '../../web/app/shell/actions';
import { createAutomation } from '../../web/app/shell/automation';
import { installGroomView, type GroomScreen } from '../../web/app/shell/groomView';
import { Messages } from '../../web/app/shell/messages';
import type { SampleEntry } from '../../web/app/shell/samples';
import { GroomController } from '../../web/app/state/controller';
import { AppState } from '../../web/app/state/state';
import { installFakeDom } from './support/fakeDom';
import { FakeService } from './support/fakeGroomService';

const obj = (text: string) => new TextEncoder().encode(text);
const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));
const SAMPLES: SampleEntry[] = [{ id: 'sample_groom', name: 'Sample groom', file: 'sample_groom.obj' }];

/** The rooms as main.ts wires them; the sample list arrives `manifestMs` after the start (a fetch). */
function app(options: { tubes?: number; manifestMs?: number; setHair?: GroomScreen['viewer']['setHair']; setGroomRunning?: (running: boolean) => void } = {}) {
  const state = new AppState();
  const service = new FakeService(options.tubes ?? 2);
  const controller = new GroomController(service, state);
  state.paramsChanged.add(() => { if (!state.restoring) void controller.requestGroom(); });
  const messages = new Messages();
  const samples = sleep(options.manifestMs ?? 0).then(() => SAMPLES);
  const document = new MeshDocument({
    state, controller, notices: messages, samples,
    fetchSample: async () => obj('v 0 0 0'),
    fetchUrl: async () => obj('v 1 1 1'),
    meshStore: createMeshStore({ indexedDB: null }),
    decodeTexture: async () => ({ width: 1, height: 1, data: new Uint8ClampedArray(4) }),
  });
  const education = new EducationMode(state, () => controller.ready());
  const written: LinkState[] = [];
  const link = new AppLink({
    state, document, education, camera: { get: () => ({ position: [0, 0, 5], target: [0, 0, 0], fov: 45 }) },
    sync: { update: (s) => { written.push(s); }, shareLink: () => 'https://example.test/#s=x' },
  });
  const actions = createActions({
    state, document, controller, link, notices: messages, education, camera: { set: () => {} },
    ui: { pickFile: () => {}, promptUrl: () => null, copyText: async () => {}, download: () => {}, exportNote: () => {} },
    appVersion: 'hairtubes test',
  });
  const nothing = (): void => {};
  const screen: GroomScreen = {
    viewer: {
      setMesh: nothing, setHair: options.setHair ?? nothing, setTubeDebug: nothing, setTexture: nothing, setSelected: nothing, applyDisplay: nothing,
      ...(options.setGroomRunning ? { setGroomRunning: options.setGroomRunning } : {}),
    },
    report: { show: nothing, setOpen: nothing },
    perf: { update: nothing },
    progress: { start: nothing, update: nothing, stop: nothing },
    tubeCard: { show: nothing, hide: nothing },
    sampleMenu: { setCurrent: nothing },
    setTitle: nothing,
  };
  installGroomView({ state, controller, document, notices: messages, screen, softwareRendering: false });
  const automation = createAutomation(actions, {
    state, controller, version: 'hairtubes test',
    education: { get step() { return education.step; }, setStep: (s) => education.setStep(s), steps: STEPS },
  });
  return { state, service, controller, messages, document, actions, automation, written };
}

let removeDom: () => void;
beforeAll(() => { removeDom = installFakeDom(); });
afterAll(() => removeDom?.());

describe('startup', () => {
  it('ready() asked as soon as window.hairtubes exists resolves with the first groom\'s stats', async () => {
    const { document, automation, controller } = app({ manifestMs: 30 });
    const started = document.openDefault(); // main.ts starts the default sample, then installs window.hairtubes
    const stats = await automation.ready();
    expect(stats).not.toBeNull();
    expect(stats).toBe(controller.last?.stats);
    expect(stats).toMatchObject({ tubes: 2, groomedTubes: 2 });
    expect(await started).toBe(stats);
  });

  it('the hair on screen is handed back for reuse only once newer hair is up', async () => {
    // A viewer that puts hair up when told to (its sliced build finishing).
    const pending = new Map<object, (up: boolean) => void>();
    const { document, state, service, controller } = app({ setHair: (b) => new Promise<boolean>((r) => { pending.set(b, r); }) });
    const up = async (buffers: object, shown = true) => {
      pending.get(buffers)!(shown);
      await sleep(0);
    };
    await document.openDefault();
    const first = controller.last!;
    await up(first.buffers);
    state.params.hairsPerTube += 1;
    await controller.requestGroom();
    expect(service.recycled.at(-1)).toBe(first.result.tubes);  // its tube results at once...
    expect(service.recycledMerged).not.toContain(first.buffers);  // ...its hair only when the new hair is up
    const second = controller.last!;
    await up(second.buffers);
    expect(service.recycledMerged).toContain(first.buffers);
    // A hair superseded before it was up (false) leaves the one on screen pinned.
    state.params.hairsPerTube += 1;
    await controller.requestGroom();
    await up(controller.last!.buffers, false);
    expect(service.recycledMerged).not.toContain(second.buffers);
  });

  it('the viewer hears that grooms run from the first one\'s start to idle, a groom asked meanwhile included', async () => {
    // (A software rasterizer's progressive frames wait meanwhile: they took the workers' CPU.)
    const heard: boolean[] = [];
    const { document, state, controller } = app({ setGroomRunning: (running) => heard.push(running) });
    await document.openDefault();
    expect(heard).toEqual([true, false]);
    heard.length = 0;
    state.params.hairsPerTube += 1;
    const first = controller.requestGroom();
    for (let i = 0; i < 100 && heard.length === 0; i++) await sleep(5);  // started (a groom runs 50 ms in the fake)
    expect(heard).toEqual([true]);
    state.params.hairsPerTube += 1;  // asked while the first runs: it supersedes it
    await Promise.all([first, controller.requestGroom()]);
    await sleep(0);
    expect(heard[0]).toBe(true);
    expect(heard.at(-1)).toBe(false);
    expect(heard.filter((r) => !r)).toHaveLength(1);
    expect(controller.running).toBeNull();
  });

  it('opens a link\'s sample with its settings and names it in the autosave', async () => {
    const { actions, state, document, written } = app();
    const link: LinkState = {
      v: 2, source: { kind: 'sample', id: 'sample_groom' },
      params: { ...state.params, hairsPerTube: 321, flip: [1] }, display: { ...state.display, percent: 40 },
    };
    const stats = await actions.openLink(link);
    expect(stats).toMatchObject({ tubes: 2 });
    expect(state.params).toMatchObject({ hairsPerTube: 321, flip: [1] }); // a link's sample keeps its flips
    expect(state.display.percent).toBe(40);
    expect(document.source).toEqual({ kind: 'sample', id: 'sample_groom' });
    // Nothing was written while the link was half applied (the old mesh still open); then the link's groom.
    expect(written.length).toBeGreaterThan(0);
    expect(written.every((s) => s.source.kind === 'sample' && s.params.hairsPerTube === 321)).toBe(true);
  });
});

describe('window.hairtubes is built from the actions', () => {
  it('setParams takes a nested partial patch, and refuses a bad one unchanged with the reason', async () => {
    const { automation, actions, state, messages } = app();
    await actions.loadSample('sample_groom');
    const before = structuredClone(state.params.fracture);
    const stats = await automation.setParams({ fracture: { enabled: true, cells: 4 } });
    expect(stats).toMatchObject({ tubes: 2 });
    expect(state.params.fracture).toEqual({ ...before, enabled: true, cells: 4 });
    await expect(automation.setParams({ fracture: { cells: -3 } })).rejects.toThrow(/fracture\.cells/);
    expect(state.params.fracture.cells).toBe(4);
    expect(messages.texts().some((t) => t.startsWith('Not applied: ') && t.includes('fracture.cells'))).toBe(true);
  });

  it('report: the loaded mesh\'s, with the groom\'s tube classes; exportFile names the kinds', async () => {
    const { automation, actions } = app();
    expect(automation.report).toBeNull();
    await actions.loadSample('sample_groom');
    expect(automation.report!.tubes.map((t) => t.class)).toEqual(['open-both', 'open-both']); // the load said 'unknown'
    await expect(automation.exportFile('nope')).rejects.toThrow(/no export "nope" \(have: obj, json, usda, hair, guides, subtubes, style\)/);
  });
});

describe('banners when another mesh opens', () => {
  const failedText = '1 of 2 tube(s) could not be groomed and were skipped: see the validation report.';

  it('the previous mesh\'s "tubes could not be groomed" banner is dismissed', async () => {
    const { actions, service, messages } = app();
    service.bad.add(1);
    await actions.openFile('a.obj', obj('v 0 0 0'));
    expect(messages.texts()).toContain(failedText);
    service.bad.clear();
    await actions.openFile('b.obj', obj('v 1 1 1'));
    expect(messages.texts()).not.toContain(failedText);
  });

  it('a failed open keeps the mesh and its banners', async () => {
    const { actions, service, messages } = app();
    service.bad.add(1);
    await actions.openFile('a.obj', obj('v 0 0 0'));
    await expect(actions.openFile('broken.obj', obj('bad'))).rejects.toThrow(/parse-error/);
    expect(messages.texts()).toContain(failedText);
    expect(messages.texts().some((t) => t.startsWith('Could not open "broken.obj"'))).toBe(true);
  });

  it('opening a mesh while the sample grooms is not a cancel; the user\'s Cancel is', async () => {
    const { actions, controller, messages } = app();
    const first = actions.loadSample('sample_groom');
    while (!controller.running) await sleep(5); // the sample is grooming
    await actions.openFile('b.obj', obj('v 1 1 1'));
    await first;
    const cancelled = 'Groom cancelled; showing the last finished hair.';
    expect(messages.texts()).not.toContain(cancelled);
    const again = actions.setParams({ seed: 7 });
    while (!controller.running) await sleep(5);
    actions.cancel();
    await again;
    expect(messages.texts()).toContain(cancelled);
  });
});
