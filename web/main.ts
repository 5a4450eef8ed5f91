// The app shell: wires the state, the panel, the viewer and the groom service (web/core/pool.ts) together.
// Flow: state change → controller (coalesced, latest wins) → pool → GroomResult → viewer, report, readouts.
import './styles.css';
import { createGroomService } from './core/pool';
import type { MeshSource, TubeResult } from './core/groomService';
import type { GroomParamsPatch, StrandBuffers } from './core/session';
import { exportObjChunks } from './io/exportObj';
import { exportJsonChunks } from './io/exportJson';
import { LoadError, meshSourceFromBytes, readDroppedFile } from './io/loaders';
import { installAutomation } from './app/automation';
import type { AutomationStats } from './app/buffers';
import { GroomController } from './app/controller';
import { el } from './app/dom';
import { installDropZone, partitionDrop } from './app/dropZone';
import { installEducation } from './app/educationSetup';
import { assignKnown, linkFor, readAutosave, readLink, writeAutosave, type SavedGroom } from './app/link';
import { Messages } from './app/messages';
import { Panel } from './app/panel';
import { PerfReadout } from './app/perfReadout';
import { ProgressBar } from './app/progressBar';
import { ReportPanel } from './app/reportPanel';
import { DEFAULT_SAMPLE, fetchManifest, fetchSample, SampleMenu, type SampleEntry } from './app/samples';
import { AppState, defaultDisplay, defaultParams } from './app/state';
import { tubeCellsFor } from './app/styleBindings';
import { installStylePanel } from './app/stylePanel';
import { decodeTextureImage, isTextureName } from './app/textureColors';
import { TubeCard } from './app/tubeCard';
import { normalizeColorSource } from './viewer/strandColors';
import { Viewer } from './viewer/viewer';
import pkg from '../package.json';

const APP_VERSION = `hairtubes ${(pkg as { version?: string }).version ?? '0.0.0'}`;

function errorText(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

async function main(): Promise<void> {
  const root = document.querySelector<HTMLElement>('#app')!;
  root.replaceChildren();
  const state = new AppState();
  const messages = new Messages();

  // --- restore: a link wins over the autosave ---
  let saved: SavedGroom | null = null;
  try {
    saved = readLink();
  } catch (error) {
    messages.show(`The link's groom settings could not be read (${errorText(error)}); using defaults.`, 'warning');
  }
  saved ??= readAutosave();

  const service = createGroomService();
  try {
    Object.assign(state.params, service.params());
  } catch {
    // The pool may not know the core's parameters before the first load; the app's defaults match the core's.
  }
  if (saved) {
    const refused = [...assignKnown(state.params, saved.params), ...assignKnown(state.display, saved.display ?? {})];
    if (refused.length) messages.show(`Ignored unknown or malformed saved settings: ${refused.slice(0, 8).join(', ')}.`, 'warning');
    // assignKnown checks kinds, not enumerations: an unknown colour source is the gradient.
    state.display.colorSource = normalizeColorSource(state.display.colorSource);
  }
  const controller = new GroomController(service, state);

  // --- layout ---
  const top = el('header', 'topbar');
  const brand = el('div', 'brand');
  brand.append(el('strong', undefined, 'hairtubes'), el('span', 'brand-sub', 'polygon hair tubes → strands'));
  const viewportHost = el('div', 'viewport');
  const panelHost = el('div', 'panel-host');
  const leftDock = el('div', 'left-dock');
  const footer = el('footer', 'statusbar');
  root.append(top, viewportHost, panelHost, leftDock, footer, messages.dom);

  let current = { name: '', sample: '' };
  const tubeDebug = new Map<number, TubeResult>();

  const viewer = new Viewer(viewportHost, state.display, (tube) => state.select(tube));
  const softwareRendering = viewer.viewport.isSoftwareRenderer();
  if (!saved?.display && softwareRendering) {
    // Measured in headless Chromium (SwiftShader), sample groom at 1000 hairs/tube: the first shaded frame took
    // 40 s, all strands as lines ~4 s a frame; a fifth of them as lines keeps the tab responsive.
    state.display.mode = 'fast';
    state.display.percent = 20;
    messages.show('Software rendering detected: showing 20 % of the strands as lines (Display → mode, display %).', 'info');
  }
  const report = new ReportPanel();
  const tubeCard = new TubeCard((tube) => state.toggleFlip(tube), () => state.select(-1));
  leftDock.append(tubeCard.dom, report.dom);
  const perf = new PerfReadout(service.workerCount);
  const progress = new ProgressBar(() => controller.cancel());
  footer.append(perf.dom);

  const sampleMenu = new SampleMenu((entry) => { void openSample(entry).catch(() => {}); });
  const { pickButton } = installDropZone((files) => { void openFiles(files); });
  const hint = el('span', 'drop-hint', 'drop a mesh anywhere · click a tube to inspect it');
  top.append(brand, sampleMenu.dom, pickButton, progress.dom, hint);

  const panel = new Panel(panelHost, state, {
    openFile: () => pickButton.click(),
    exportObj: () => download('strands.obj', exportObjChunks, 'text/plain'),
    exportJson: () => download('strands.json', exportJsonChunks, 'application/json'),
    copyLink: () => {
      const url = linkFor(snapshot());
      void navigator.clipboard?.writeText(url).then(
        () => messages.show('Link copied: it reproduces these settings on the same sample.', 'info'),
        () => messages.show(url, 'info', 15000),
      );
    },
    resetParams: () => {
      const flip = state.params.flip;
      state.setParams({ ...defaultParams(), flip });
      Object.assign(state.display, defaultDisplay());
      panel.refresh();
      state.notifyDisplay();
    },
  });
  // Clump, Frizz, Strays, Fracture: the panel's extension slot (between Distribution and Display).
  installStylePanel(panel, state);
  // A colour source with nothing to show (no texture, no UVs, no vertex colours) falls back to the gradient: say why.
  viewer.hair.onColorNote = (note) => { if (note) messages.show(note, 'warning', 10000); };

  function download(name: string, chunks: (buffers: StrandBuffers) => string[], type: string): void {
    const buffers = controller.last?.buffers;
    if (!buffers || buffers.offsets.length < 2) { messages.show('No finished hair to export yet.', 'warning'); return; }
    const url = URL.createObjectURL(new Blob(chunks(buffers), { type }));
    const link = el('a');
    link.href = url;
    link.download = `${current.name.replace(/\.[^.]+$/, '') || 'hairtubes'}-${name}`;
    link.click();
    window.setTimeout(() => URL.revokeObjectURL(url), 5000);
  }

  // --- state → work ---
  let autosaveTimer = 0;
  const snapshot = (): SavedGroom => ({ v: 1, params: structuredClone(state.params), display: { ...state.display }, sample: current.sample || undefined });
  const autosave = (): void => {
    window.clearTimeout(autosaveTimer);
    autosaveTimer = window.setTimeout(() => writeAutosave(snapshot()), 400);
  };
  state.paramsChanged.add(() => { void controller.requestGroom(); autosave(); });
  state.displayChanged.add(() => { viewer.applyDisplay(); autosave(); });
  state.selectionChanged.add((tube) => { viewer.setSelected(tube); showTubeCard(); });

  function showTubeCard(): void {
    const tube = state.selectedTube;
    if (tube < 0) { tubeCard.hide(); return; }
    const stats = controller.last?.result.stats.tubes.find((t) => t.id === tube);
    const tubeReport = controller.loaded?.report.tubes.find((t) => t.id === tube);
    tubeCard.show(tube, stats, tubeReport, state.params.flip.includes(tube),
      { enabled: state.params.fracture.enabled, ...tubeCellsFor(state.params.fracture, tube) });
  }

  // --- work → screen ---
  let announcedErrorsFor = '';
  controller.groomStarted.add(() => { tubeDebug.clear(); progress.start(); });
  controller.progress.add((p) => progress.update(p));
  controller.tubeArrived.add((t) => { if (t.debug) tubeDebug.set(t.tube, t); });
  // Progressive hair while a groom streams in; not on a software rasterizer, where each partial frame costs
  // most of a second and delayed the complete groom from ~1 s to 16 s (measured on the sample).
  controller.partial.add((buffers) => { if (!softwareRendering) viewer.setHair(buffers); });
  controller.groomCancelled.add(() => messages.show('Groom cancelled; showing the last finished hair.', 'info'));
  controller.idle.add(() => progress.stop());
  controller.error.add(({ message }) => messages.error(message));
  controller.groomDone.add((done) => {
    viewer.setHair(done.buffers);
    const tubes = done.result.tubes.map((t) => (t.debug ? t : tubeDebug.get(t.tube) ?? t));
    if (tubes.some((t) => t.debug) && controller.loaded) {
      viewer.setTubeDebug(tubes, controller.loaded.mesh.meshPositions.length / 3);
    }
    report.show(current.name, controller.loaded?.report ?? null, done.result.stats.tubes);
    perf.update(done.stats);
    showTubeCard();
    const failed = done.stats.errors.length;
    const key = `${current.name}#${failed}`;
    if (failed > 0 && announcedErrorsFor !== key) {
      announcedErrorsFor = key;
      report.setOpen(true);
      messages.show(`${failed} of ${done.stats.tubes} tube(s) could not be groomed and were skipped: see the validation report.`, 'warning');
    }
  });
  window.setInterval(() => perf.setFps(viewer.viewport.fps()), 500);

  // --- loading ---
  /** keepFlip: the tube ids still refer to this mesh (a link's sample); keepTexture: a texture came with it. */
  async function openMesh(name: string, source: () => Promise<MeshSource>, sample = '', keepFlip = false, keepTexture = false): Promise<AutomationStats | null> {
    let result;
    try {
      result = await controller.load(await source());
    } catch (error) {
      const text = error instanceof LoadError ? error.message : `Could not open "${name}": ${errorText(error)}`;
      messages.error(`${text}${/[.!?]$/.test(text) ? '' : '.'} The current groom is unchanged.`);
      throw error;
    }
    current = { name, sample };
    sampleMenu.setCurrent(sample);
    announcedErrorsFor = '';
    state.select(-1);
    viewer.setMesh(result.mesh);
    report.show(name, result.report);
    document.title = `${name} — hairtubes`;
    if (!keepFlip && state.params.flip.length) state.params.flip = [];
    if (!keepFlip && state.params.fracture.tubeCells.length) state.params.fracture = { ...state.params.fracture, tubeCells: [] };
    if (!keepTexture) viewer.setTexture(null); // the old texture belongs to the old mesh
    panel.refresh();
    autosave();
    return controller.requestGroom();
  }

  async function openFiles(files: File[]): Promise<void> {
    const { mesh, texture, ignored } = partitionDrop(files);
    if (ignored.length) {
      const opened = [mesh, texture].flatMap((f) => (f ? [`"${f.name}"`] : [])).join(' and ');
      messages.show(`${files.length} files dropped; opening ${opened} (one mesh and one texture at a time).`, 'info');
    }
    // Decode the texture while the mesh loads; a glTF's UVs have v down, OBJ/PLY's v up.
    const textureDone = texture ? openTexture(texture.name, texture, mesh?.name ?? current.name).catch(() => {}) : Promise.resolve();
    if (mesh) await openMesh(mesh.name, () => readDroppedFile(mesh), '', false, texture !== null).catch(() => {});
    await textureDone;
  }

  /** Decode a texture image and colour the strands by it (Display → colour: texture). Rejects after saying why. */
  async function openTexture(name: string, blob: Blob, meshName: string): Promise<void> {
    let image;
    try {
      image = await decodeTextureImage(blob);
    } catch (error) {
      messages.error(`Could not read the texture "${name}": ${errorText(error)}. The strand colours are unchanged.`);
      throw error;
    }
    viewer.setTexture({ image, flipV: !/\.(glb|gltf)$/i.test(meshName) });
    state.setDisplay({ colorSource: 'texture' });
    panel.refresh();
    messages.show(`Texture "${name}" (${image.width} × ${image.height}): each strand takes its colour at its root UV (Display → colour).`, 'info');
  }

  async function openSample(entry: SampleEntry, keepFlip = false): Promise<AutomationStats | null> {
    return openMesh(entry.name || entry.id, async () => meshSourceFromBytes(entry.file, await fetchSample(entry)), entry.id, keepFlip);
  }

  let manifest: SampleEntry[] = [];
  const manifestReady = fetchManifest().then(
    (entries) => { manifest = entries; sampleMenu.setEntries(entries); },
    (error: unknown) => { sampleMenu.setEntries([]); messages.show(`No samples: ${errorText(error)}. Drop a mesh to start.`, 'warning'); },
  );

  // --- education mode (app/educationSetup.ts): the step-through of the method; EducationMode.changed / setStep
  // are what a link can drive ---
  const education = installEducation({ state, controller, viewer, panel, dock: leftDock });

  // --- automation ---
  installAutomation({
    education: education.automation,
    state: { params: state.params, display: state.display },
    get stats() { return controller.last?.stats ?? null; },
    ready: () => controller.ready(),
    setParams: (patch: GroomParamsPatch) => {
      state.setParams(patch);
      panel.refresh();
      return controller.ready();
    },
    loadSample: async (id: string) => {
      await manifestReady;
      const entry = manifest.find((e) => e.id === id);
      if (!entry) throw new Error(`no sample "${id}" (have: ${manifest.map((e) => e.id).join(', ') || 'none'})`);
      return openSample(entry);
    },
    // As if dropped: a mesh, or a texture image for the mesh that is open.
    loadFile: async (name: string, bytes: Uint8Array) => {
      if (!isTextureName(name)) return openMesh(name, () => meshSourceFromBytes(name, bytes));
      await openTexture(name, new Blob([bytes.slice()]), current.name);
      return controller.ready();
    },
    setDisplay: (patch) => { state.setDisplay(patch); panel.refresh(); },
    select: (tube: number) => state.select(tube),
    get report() { return controller.loaded?.report ?? null; },
    version: APP_VERSION,
  });

  window.addEventListener('keydown', (e) => {
    const target = e.target as HTMLElement | null;
    if (target && (target.tagName === 'INPUT' || target.tagName === 'SELECT' || target.tagName === 'TEXTAREA' || target.isContentEditable)) return;
    if (e.key === 'f') viewer.frameAll();
    else if (e.key === 'Escape') state.select(-1);
  });

  // --- start: the saved sample, else the default sample, so hair is on screen ---
  await manifestReady;
  const startId = saved?.sample && manifest.some((e) => e.id === saved!.sample) ? saved.sample : DEFAULT_SAMPLE;
  const start = manifest.find((e) => e.id === startId) ?? manifest[0];
  if (start) await openSample(start, start.id === saved?.sample).catch(() => {});
  root.dataset.ready = 'true';
}

void main();
