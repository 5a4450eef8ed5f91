// The app shell: wires the state, the panel, the viewer and the groom service (web/core/pool.ts) together.
// Flow: state change → controller (coalesced, latest wins) → pool → GroomResult → viewer, report, readouts.
import './styles.css';
import { createGroomService } from './core/pool';
import type { MeshSource, TubeResult } from './core/groomService';
import type { GroomParamsPatch } from './core/session';
import { generateObjChunks } from './io/exportObj';
import { generateJsonChunks } from './io/exportJson';
import { exportHair } from './io/exportHair';
import { generateGuidesObjChunks, generateSubTubesObjChunks } from './io/exportObjExtras';
import { exportStyleJson } from './io/exportStyle';
import { exportUsdChunksAsync } from './io/exportUsd';
import { collectChunksAsync } from './io/chunks';
import { checkSize, LoadError, meshSourceFromBytes } from './io/loaders';
import { installAutomation } from './app/shell/automation';
import type { AutomationStats } from './app/state/buffers';
import { GroomController } from './app/state/controller';
import { el } from './app/shell/dom';
import { installDropZone, partitionDrop } from './app/shell/dropZone';
import { installEducation } from './app/education/educationSetup';
import { LINK_SCHEMA_VERSION, type LinkCamera, type LinkSource, type LinkState } from './app/link/linkSchema';
import { checkMeshMatch, createMeshStore, hashBytes, type MeshMeta } from './app/link/meshStore';
import { browserUrlEnv, restoreState, UrlSync } from './app/link/urlSync';
import { fetchMeshUrl, meshNameFromUrl } from './app/link/meshUrl';
import { Messages } from './app/shell/messages';
import { Panel } from './app/panel/panel';
import { PerfReadout } from './app/shell/perfReadout';
import { ProgressBar } from './app/shell/progressBar';
import { ReportPanel } from './app/shell/reportPanel';
import { DEFAULT_SAMPLE, fetchManifest, fetchSample, SampleMenu, type SampleEntry } from './app/shell/samples';
import { AppState, defaultDisplay, defaultParams } from './app/state/state';
import { tubeCellsFor } from './app/panel/styleBindings';
import { installStylePanel } from './app/panel/stylePanel';
import { decodeTextureImage, isTextureName } from './viewer/textureColors';
import { TubeCard } from './app/shell/tubeCard';
import { normalizeColorSource } from './viewer/strandColors';
import { Viewer } from './viewer/viewer';
import pkg from '../package.json';

const APP_VERSION = `hairtubes ${(pkg as { version?: string }).version ?? '0.0.0'}`;

function errorText(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/** localStorage, or null where it is unavailable (private mode, sandboxed frames). */
function safeStorage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

type TubeDebug = NonNullable<TubeResult['debug']>;

/** Every tube's medial axis as guide polylines (tube id per polyline), for the guides OBJ and the USD guides. */
function guidesOf(tubes: readonly TubeResult[], debugOf: (t: TubeResult) => TubeDebug | undefined): { points: Float32Array; offsets: Uint32Array; tube: Uint32Array } {
  const points: number[] = [];
  const offsets = [0];
  const ids: number[] = [];
  for (const t of tubes) {
    const d = debugOf(t);
    if (!d || t.stats.status !== 'ok') continue;
    for (let i = 0; i + 1 < d.medialOffsets.length; i++) {
      for (let p = d.medialOffsets[i]; p < d.medialOffsets[i + 1]; p++) points.push(d.medialPoints[3 * p], d.medialPoints[3 * p + 1], d.medialPoints[3 * p + 2]);
      offsets.push(points.length / 3);
      ids.push(t.tube);
    }
  }
  return { points: new Float32Array(points), offsets: new Uint32Array(offsets), tube: new Uint32Array(ids) };
}

/** The fracture sub-tubes of every tube, merged (ring indices rebased), for the sub-tubes OBJ. */
function subTubesOf(tubes: readonly TubeResult[], debugOf: (t: TubeResult) => TubeDebug | undefined): { ringPoints: Float32Array; ringOffsets: Uint32Array; info: Uint32Array } {
  const points: number[] = [];
  const offsets = [0];
  const info: number[] = [];
  for (const t of tubes) {
    const d = debugOf(t);
    if (!d || t.stats.status !== 'ok') continue;
    const ringBase = offsets.length - 1;
    for (let r = 0; r + 1 < d.subTubeRingOffsets.length; r++) {
      for (let p = d.subTubeRingOffsets[r]; p < d.subTubeRingOffsets[r + 1]; p++) points.push(d.subTubeRingPoints[3 * p], d.subTubeRingPoints[3 * p + 1], d.subTubeRingPoints[3 * p + 2]);
      offsets.push(points.length / 3);
    }
    for (let k = 0; k + 3 < d.subTubeInfo.length; k += 4) info.push(d.subTubeInfo[k], d.subTubeInfo[k + 1], d.subTubeInfo[k + 2] + ringBase, d.subTubeInfo[k + 3]);
  }
  return { ringPoints: new Float32Array(points), ringOffsets: new Uint32Array(offsets), info: new Uint32Array(info) };
}

async function main(): Promise<void> {
  const root = document.querySelector<HTMLElement>('#app')!;
  root.replaceChildren();
  const state = new AppState();
  const messages = new Messages();

  // --- restore: a link wins over the autosave; both are untrusted and validated (linkSchema.ts) ---
  const restored = restoreState(location.hash, safeStorage());
  if (restored.linkError) messages.show(`${restored.linkError} Opening the default groom instead.`, 'warning');
  const saved: LinkState | null = restored.from === 'none' ? null : restored.state;
  if (saved && restored.from !== 'none' && restored.warnings.length) {
    const where = restored.from === 'link' ? 'the link' : 'the saved groom';
    messages.show(`Some settings in ${where} were not valid and were reset: ${restored.warnings.slice(0, 6).join('; ')}.`, 'warning');
  }
  const meshStore = createMeshStore();

  const service = createGroomService();
  try {
    Object.assign(state.params, service.params());
  } catch {
    // The pool may not know the core's parameters before the first load; the app's defaults match the core's.
  }
  if (saved) {
    // Complete and valid already (every key present, ranges checked; the core checks them again).
    Object.assign(state.params, structuredClone(saved.params));
    Object.assign(state.display, saved.display);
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

  let current: { name: string; sample: string; source: LinkSource | null } = { name: '', sample: '', source: null };
  /** A link's local mesh not found on this machine: the file the user is asked to drop, and the link's per-tube
   * settings to put back when it arrives. */
  let awaitedFile: { meta: MeshMeta; flip: number[]; tubeCells: Array<[number, number]> } | null = null;
  const tubeDebug = new Map<number, TubeResult>();

  const viewer = new Viewer(viewportHost, state.display, (tube) => state.select(tube));
  const softwareRendering = viewer.viewport.isSoftwareRenderer();
  if (!saved && softwareRendering) {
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
    openUrl: () => {
      const url = window.prompt('Mesh URL (https, .obj/.ply/.glb/.gltf/.stl; the server must allow cross-origin requests):');
      if (url) void openUrl(url).catch(() => {});
    },
    exportObj: () => { void exportStrands('obj'); },
    exportJson: () => { void exportStrands('json'); },
    exportUsd: () => { void exportStrands('usda'); },
    exportHair: () => { void exportStrands('hair'); },
    exportGuides: () => { void exportStrands('guides'); },
    exportSubTubes: () => { void exportStrands('subtubes'); },
    exportStyle: () => { void exportStrands('style'); },
    copyLink: () => {
      const url = sync.shareLink(snapshot());
      const note = current.source?.kind === 'file'
        ? `Link copied. It names the local file "${current.source.name}": whoever opens it is asked to drop that same file.`
        : 'Link copied: it reproduces this groom exactly (same mesh, settings, camera).';
      void navigator.clipboard?.writeText(url).then(
        () => messages.show(note, 'info'),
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

  type ExportKind = 'obj' | 'json' | 'usda' | 'hair' | 'guides' | 'subtubes' | 'style';
  const EXPORTS: Record<ExportKind, { suffix: string; type: string }> = {
    obj: { suffix: 'strands.obj', type: 'text/plain' },
    json: { suffix: 'strands.json', type: 'application/json' },
    usda: { suffix: 'strands.usda', type: 'text/plain' },
    hair: { suffix: 'strands.hair', type: 'application/octet-stream' },
    guides: { suffix: 'guides.obj', type: 'text/plain' },
    subtubes: { suffix: 'subtubes.obj', type: 'text/plain' },
    style: { suffix: 'style.json', type: 'application/json' },
  };

  /** Build an export and download it. Text formats are built in chunks that yield to the page (no freeze). */
  async function exportStrands(kind: ExportKind): Promise<string> {
    const buffers = controller.last?.buffers;
    if (kind !== 'style' && (!buffers || buffers.offsets.length < 2)) {
      messages.show('No finished hair to export yet.', 'warning');
      throw new Error('no finished hair to export');
    }
    const tubes = controller.last?.result.tubes ?? [];
    const debugOf = (t: TubeResult) => t.debug ?? tubeDebug.get(t.tube)?.debug;
    let parts: BlobPart[];
    const started = performance.now();
    const progress = (fraction: number): void => { if (performance.now() - started > 300) perf.setNote(`exporting ${Math.round(fraction * 100)} %`); };
    if (kind === 'style') {
      parts = [exportStyleJson(state.params, { app: APP_VERSION })];
    } else if (kind === 'hair') {
      parts = [exportHair(buffers!) as Uint8Array<ArrayBuffer>];
    } else if (kind === 'usda') {
      parts = await exportUsdChunksAsync(buffers!, { onProgress: progress, guides: guidesOf(tubes, debugOf) });
    } else if (kind === 'guides') {
      const g = guidesOf(tubes, debugOf);
      parts = await collectChunksAsync(generateGuidesObjChunks(g.points, g.offsets, g.tube));
    } else if (kind === 'subtubes') {
      const sub = subTubesOf(tubes, debugOf);
      if (sub.info.length === 0) {
        messages.show('No sub-tubes to export: turn Fracture on first.', 'warning');
        throw new Error('no sub-tubes');
      }
      parts = await collectChunksAsync(generateSubTubesObjChunks(sub));
    } else {
      parts = await collectChunksAsync((kind === 'obj' ? generateObjChunks : generateJsonChunks)(buffers!));
    }
    perf.setNote('');
    const name = `${current.name.replace(/\.[^.]+$/, '') || 'hairtubes'}-${EXPORTS[kind].suffix}`;
    const url = URL.createObjectURL(new Blob(parts, { type: EXPORTS[kind].type }));
    const link = el('a');
    link.href = url;
    link.download = name;
    link.click();
    window.setTimeout(() => URL.revokeObjectURL(url), 10000);
    return name;
  }

  // --- state → work; the whole state → the URL (debounced replaceState) and the autosave ---
  const sync = new UrlSync(browserUrlEnv(), {
    onTooLong: (chars) => messages.show(`This groom's link would be ${chars.toLocaleString()} characters, over the limit; it is not saved in the URL.`, 'warning'),
  });
  const snapshot = (): LinkState => ({
    v: LINK_SCHEMA_VERSION,
    source: current.source ?? { kind: 'sample', id: DEFAULT_SAMPLE },
    // The user's params: while the education mode is on it forces field/geodesic, and a reload must not keep that.
    params: userParams(structuredClone(state.params)),
    display: { ...state.display },
    camera: viewer.viewport.getCamera(),
    ...educationSnapshot(),
  });
  // Filled in once the education mode exists (below).
  let educationSnapshot: () => Partial<Pick<LinkState, 'education'>> = () => ({});
  let userParams = <T,>(params: T): T => params;
  // Nothing is written before the first mesh is open: the link being opened must not be overwritten half-applied.
  const autosave = (): void => { if (current.source) sync.update(snapshot()); };
  viewer.viewport.onCameraEnd = autosave;
  sync.onNavigate((result) => {
    if (result.ok) void applyLinkState(result.state).catch(() => {});
    else if (result.reason !== 'absent') messages.show(result.message, 'warning');
  });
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
  // The pool resends a tube's debug layers only when they changed, so the last ones are kept per tube until the
  // mesh changes (clearing them per groom lost every tube not resent: the overlays showed only a flipped tube).
  controller.groomStarted.add(() => progress.start());
  controller.progress.add((p) => progress.update(p));
  controller.tubeArrived.add((t) => {
    if (t.debug) tubeDebug.set(t.tube, t);
    else if (t.stats.status !== 'ok') tubeDebug.delete(t.tube);
  });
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
  async function openMesh(name: string, source: () => Promise<MeshSource>, origin: LinkSource, keepFlip = false, keepTexture = false): Promise<AutomationStats | null> {
    const sample = origin.kind === 'sample' ? origin.id : '';
    let result;
    try {
      result = await controller.load(await source());
    } catch (error) {
      const text = error instanceof LoadError ? error.message : `Could not open "${name}": ${errorText(error)}`;
      messages.error(`${text}${/[.!?]$/.test(text) ? '' : '.'} The current groom is unchanged.`);
      throw error;
    }
    current = { name, sample, source: origin };
    tubeDebug.clear();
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
    if (mesh) await openDroppedMesh(mesh, texture !== null).catch(() => {});
    await textureDone;
  }

  /**
   * A dropped (or picked) mesh file: hashed and kept in IndexedDB, so a link naming it (name + sha256) reopens on
   * this machine. When a link asked for a file, a different one is flagged but opened.
   */
  async function openDroppedMesh(file: File, keepTexture: boolean): Promise<AutomationStats | null> {
    let bytes: Uint8Array;
    try {
      checkSize(file.name, file.size);
      bytes = new Uint8Array(await file.arrayBuffer());
    } catch (error) {
      const text = error instanceof LoadError ? error.message : `Could not read "${file.name}": ${errorText(error)}`;
      messages.error(`${text} The current groom is unchanged.`);
      throw error;
    }
    let meta: MeshMeta;
    try {
      meta = { name: file.name, bytes: bytes.byteLength, sha256: await hashBytes(bytes) };
    } catch {
      meta = { name: file.name, bytes: bytes.byteLength, sha256: '0'.repeat(64) };  // no crypto.subtle (not https)
    }
    const awaited = awaitedFile;
    let keep = false;
    if (awaited) {
      const match = checkMeshMatch(meta, awaited.meta);
      if (match.ok) {
        state.params.flip = awaited.flip;
        state.params.fracture = { ...state.params.fracture, tubeCells: awaited.tubeCells };
        keep = true;
      } else {
        messages.show(`This is not the mesh the link was made with (${match.message}); its per-tube settings are not applied.`, 'warning', 12000);
      }
    }
    const stats = await openMesh(file.name, () => meshSourceFromBytes(file.name, bytes), { kind: 'file', ...meta }, keep, keepTexture);
    awaitedFile = null;
    void meshStore.saveMesh(file.name, bytes).catch(() => {});
    return stats;
  }

  /** A mesh from an https URL (a link's source, or File → Open mesh from URL). */
  async function openUrl(url: string, keepFlip = false): Promise<AutomationStats | null> {
    let bytes: Uint8Array;
    try {
      bytes = await fetchMeshUrl(url);
    } catch (error) {
      messages.error(`${errorText(error)} The current groom is unchanged.`);
      throw error;
    }
    const name = meshNameFromUrl(url);
    return openMesh(name, () => meshSourceFromBytes(name, bytes), { kind: 'url', url: new URL(url).href }, keepFlip);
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
    return openMesh(entry.name || entry.id, async () => meshSourceFromBytes(entry.file, await fetchSample(entry)), { kind: 'sample', id: entry.id }, keepFlip);
  }

  /**
   * Open a link's state: its settings, then its mesh (sample, URL, or a local file from IndexedDB — else the user
   * is asked to drop it), then its camera and education step. Never throws past a message.
   */
  async function applyLinkState(link: LinkState): Promise<AutomationStats | null> {
    Object.assign(state.params, structuredClone(link.params));
    Object.assign(state.display, link.display);
    state.display.colorSource = normalizeColorSource(state.display.colorSource);
    panel.refresh();
    state.notifyDisplay();
    await manifestReady;
    const source = link.source;
    let stats: AutomationStats | null = null;
    if (source.kind === 'url') {
      stats = await openUrl(source.url, true).catch(() => openDefaultSample());
    } else if (source.kind === 'file') {
      const stored = await meshStore.loadMesh(source.sha256).catch(() => null);
      if (stored) {
        const bytes = new Uint8Array(stored.data);
        stats = await openMesh(source.name, () => meshSourceFromBytes(source.name, bytes), { kind: 'file', name: source.name, bytes: source.bytes, sha256: source.sha256 }, true)
          .catch(() => openDefaultSample());
      } else {
        awaitedFile = { meta: { name: source.name, bytes: source.bytes, sha256: source.sha256 }, flip: link.params.flip, tubeCells: link.params.fracture.tubeCells };
        messages.show(`This link was made with the local file "${source.name}" (${source.bytes.toLocaleString()} bytes): drop that file to see its groom. Showing the sample meanwhile.`, 'warning', 30000);
        stats = await openDefaultSample();
      }
    } else {
      const entry = manifest.find((e) => e.id === source.id);
      if (!entry) messages.show(`The link's sample "${source.id}" is not in this version; opening the default sample.`, 'warning');
      stats = await (entry ? openSample(entry, true) : openDefaultSample()).catch(() => null);
    }
    if (link.camera) viewer.viewport.setCamera(link.camera);
    applyEducation(link);
    return stats;
  }
  let applyEducation: (link: LinkState) => void = () => {};

  async function openDefaultSample(): Promise<AutomationStats | null> {
    await manifestReady;
    const entry = manifest.find((e) => e.id === DEFAULT_SAMPLE) ?? manifest[0];
    return entry ? openSample(entry).catch(() => null) : null;
  }

  let manifest: SampleEntry[] = [];
  const manifestReady = fetchManifest().then(
    (entries) => { manifest = entries; sampleMenu.setEntries(entries); },
    (error: unknown) => { sampleMenu.setEntries([]); messages.show(`No samples: ${errorText(error)}. Drop a mesh to start.`, 'warning'); },
  );

  // --- education mode (app/educationSetup.ts): the step-through of the method; EducationMode.changed / setStep
  // are what a link can drive ---
  const education = installEducation({ state, controller, viewer, panel, dock: leftDock });
  educationSnapshot = () => (education.mode.step === 'off' ? {} : { education: { step: education.mode.step } });
  userParams = (params) => education.mode.withUserParams(params as never) as typeof params;
  applyEducation = (link) => { void education.mode.setStep(link.education?.step ?? 'off').catch(() => {}); };
  education.mode.changed.add(() => autosave());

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
      if (!isTextureName(name)) return openDroppedMesh(new File([bytes.slice()], name), false);
      await openTexture(name, new Blob([bytes.slice()]), current.name);
      return controller.ready();
    },
    loadUrl: (url: string) => openUrl(url),
    link: () => sync.shareLink(snapshot()),
    openLink: async (hash: string) => {
      const result = restoreState(hash, null);
      if (result.from === 'none') throw new Error(result.linkError ?? 'no hairtubes state in that fragment');
      return applyLinkState(result.state);
    },
    exportFile: (kind: string) => {
      if (!(kind in EXPORTS)) return Promise.reject(new Error(`no export "${kind}" (have: ${Object.keys(EXPORTS).join(', ')})`));
      return exportStrands(kind as ExportKind);
    },
    setCamera: (camera: LinkCamera) => { viewer.viewport.setCamera(camera); autosave(); },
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

  // --- start: the link's (or the autosave's) groom, else the default sample, so hair is on screen ---
  if (saved) await applyLinkState(saved);
  else await openDefaultSample();
  autosave();
  root.dataset.ready = 'true';
}

void main();
