// The app shell: builds the rooms and wires them together; the work is theirs.
// Flow: action (panel, drop, automation) → state / document → controller (coalesced, latest wins) → pool →
// GroomResult → screen (shell/groomView.ts); state and document → URL and autosave (link/appLink.ts).
import './styles.css';
import { createGroomService } from './core/pool';
import { MeshDocument } from './app/document/meshDocument';
import { EducationMode } from './app/education/education';
import { installEducation } from './app/education/educationSetup';
import { AppLink } from './app/link/appLink';
import { createMeshStore } from './app/link/meshStore';
import { fetchMeshUrl } from './app/link/meshUrl';
import { browserUrlEnv, restoreState, UrlSync } from './app/link/urlSync';
import { Panel } from './app/panel/panel';
import { installStylePanel } from './app/panel/stylePanel';
import { createActions } from './app/shell/actions';
import { createAutomation, installAutomation } from './app/shell/automation';
import { el } from './app/shell/dom';
import { download } from './app/shell/download';
import { installDropZone } from './app/shell/dropZone';
import { installGroomView } from './app/shell/groomView';
import { MESH_SCOPE, Messages } from './app/shell/messages';
import { PerfReadout } from './app/shell/perfReadout';
import { ProgressBar } from './app/shell/progressBar';
import { ReportPanel } from './app/shell/reportPanel';
import { fetchManifest, fetchSample, SampleMenu, type SampleEntry } from './app/shell/samples';
import { TubeCard } from './app/shell/tubeCard';
import { GroomController } from './app/state/controller';
import { AppState } from './app/state/state';
import { decodeTextureImage } from './viewer/textureColors';
import { Viewer } from './viewer/viewer';
import { SOFTWARE_STRAND_CAP } from './viewer/hairView';
import pkg from '../package.json';

const APP_VERSION = `hairtubes ${(pkg as { version?: string }).version ?? '0.0.0'}`;

/** localStorage, or null where it is unavailable (private mode, sandboxed frames). */
function safeStorage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

function main(): void {
  const root = document.querySelector<HTMLElement>('#app')!;
  root.replaceChildren();
  const state = new AppState();
  const messages = new Messages();

  // --- restore: a link wins over the autosave; both are untrusted and validated (linkSchema.ts) ---
  const restored = restoreState(location.hash, safeStorage());
  if (restored.linkError) messages.show(`${restored.linkError} Opening the default groom instead.`, 'warning');
  const saved = restored.from === 'none' ? null : restored.state;
  if (restored.from !== 'none' && restored.warnings.length) {
    const where = restored.from === 'link' ? 'the link' : 'the saved groom';
    messages.show(`Some settings in ${where} were not valid and were reset: ${restored.warnings.slice(0, 6).join('; ')}.`, 'warning');
  }

  const service = createGroomService();
  const controller = new GroomController(service, state);
  // A restore is applied before its mesh opens, and that open grooms: no groom of the old mesh with it.
  // A drag's changes are live: previewed only, until the release grooms exactly (GroomController.requestGroom).
  state.paramsChanged.add(({ live }) => { if (!state.restoring) void controller.requestGroom({ live }); });

  // --- layout ---
  const top = el('header', 'topbar');
  const brand = el('div', 'brand');
  brand.append(el('strong', undefined, 'hairtubes'), el('span', 'brand-sub', 'polygon hair tubes → strands'));
  const viewportHost = el('div', 'viewport');
  const panelHost = el('div', 'panel-host');
  const leftDock = el('div', 'left-dock');
  const footer = el('footer', 'statusbar');
  root.append(top, viewportHost, panelHost, leftDock, footer, messages.dom);

  const viewer = new Viewer(viewportHost, state.display, (tube) => state.select(tube));
  const softwareRendering = viewer.viewport.isSoftwareRenderer();
  if (!saved && softwareRendering) {
    // Measured in headless Chromium (SwiftShader), sample groom at 1000 hairs/tube: the first shaded frame took
    // 40 s, all strands as lines ~4 s a frame; a fifth of them as lines keeps the tab responsive.
    state.setDisplay({ mode: 'fast', percent: 20 });
    messages.show(`Software rendering detected: showing 20 % of the strands as lines, at most ${SOFTWARE_STRAND_CAP.toLocaleString('en-US')} (Display → mode, display %).`, 'info');
  }
  // A colour source with nothing to show (no texture, no UVs, no vertex colours) falls back to the gradient: say why.
  viewer.hair.onColorNote = (note) => { if (note) messages.show(note, 'warning', { timeoutMs: 10000, scope: MESH_SCOPE }); };
  // One cap banner at a time: a new share (another groom, another display %) replaces the last one's banner.
  let dismissCapNote: (() => void) | null = null;
  viewer.hair.onCapNote = (note) => {
    dismissCapNote?.();
    dismissCapNote = note ? messages.show(note, 'info', { timeoutMs: 10000 }) : null;
  };

  const samples: Promise<SampleEntry[]> = fetchManifest().catch((error: unknown) => {
    messages.show(`No samples: ${error instanceof Error ? error.message : String(error)}. Drop a mesh to start.`, 'warning');
    return [];
  });
  const meshDocument = new MeshDocument({
    state, controller, notices: messages, samples, fetchSample, fetchUrl: (url) => fetchMeshUrl(url),
    meshStore: createMeshStore(), decodeTexture: decodeTextureImage,
  });
  const education = new EducationMode(state, () => controller.ready());
  const sync = new UrlSync(browserUrlEnv(), {
    onTooLong: (chars) => messages.show(`This groom's link would be ${chars.toLocaleString()} characters, over the limit; it is not saved in the URL.`, 'warning'),
  });
  const link = new AppLink({ state, document: meshDocument, camera: { get: () => viewer.viewport.getCamera() }, education, sync });
  viewer.viewport.onCameraEnd = () => link.autosave();

  const drops = installDropZone();
  const perf = new PerfReadout(service.workerCount);
  const actions = createActions({
    state, document: meshDocument, controller, link, notices: messages, education,
    camera: { set: (camera) => viewer.viewport.setCamera(camera) },
    ui: {
      pickFile: () => drops.pickButton.click(),
      promptUrl: () => window.prompt('Mesh URL (https, .obj/.ply/.glb/.gltf/.stl; the server must allow cross-origin requests):'),
      copyText: (text) => navigator.clipboard?.writeText(text) ?? Promise.reject(new Error('no clipboard')),
      download,
      exportNote: (text) => perf.setNote(text),
    },
    appVersion: APP_VERSION,
  });
  drops.files.add((files) => { void actions.openFiles(files); });
  sync.onNavigate((result) => {
    if (result.ok) void actions.openLink(result.state).catch(() => {});
    else if (result.reason !== 'absent') messages.show(result.message, 'warning');
  });

  // --- screen ---
  const report = new ReportPanel();
  const tubeCard = new TubeCard((tube) => actions.toggleFlip(tube), () => actions.select(-1));
  leftDock.append(tubeCard.dom, report.dom);
  const progress = new ProgressBar(() => actions.cancel());
  footer.append(perf.dom);
  const sampleMenu = new SampleMenu((entry) => { void actions.loadSample(entry.id).catch(() => {}); });
  void samples.then((entries) => sampleMenu.setEntries(entries));
  const hint = el('span', 'drop-hint', 'drop a mesh anywhere · click a tube to inspect it');
  top.append(brand, sampleMenu.dom, drops.pickButton, progress.dom, hint);
  installGroomView({
    state, controller, document: meshDocument, notices: messages, softwareRendering,
    screen: { viewer, report, perf, progress, tubeCard, sampleMenu, setTitle: (title) => { document.title = title; } },
  });
  window.setInterval(() => perf.setFps(viewer.viewport.fps()), 500);

  const panel = new Panel(panelHost, state, actions);
  // Clump, Frizz, Strays, Fracture: the panel's extension slot (between Distribution and Display).
  installStylePanel(panel, state, actions);
  // The step-through of the method (app/education): its card, layers, keys and window.hairtubes.education.
  const learn = installEducation({ mode: education, state, controller, viewer, panel, dock: leftDock });

  window.addEventListener('keydown', (e) => {
    const target = e.target as HTMLElement | null;
    if (target && (target.tagName === 'INPUT' || target.tagName === 'SELECT' || target.tagName === 'TEXTAREA' || target.isContentEditable)) return;
    if (e.key === 'f') viewer.frameAll();
    else if (e.key === 'Escape') actions.select(-1);
  });

  // --- start: the link's (or the autosave's) groom, else the default sample, so hair is on screen ---
  const started = saved ? actions.openLink(saved) : meshDocument.openDefault();
  installAutomation(createAutomation(actions, { state, controller, education: learn.automation, version: APP_VERSION, service, hair: viewer.hair }));
  void started.catch(() => null).then(() => { link.autosave(); root.dataset.ready = 'true'; });
}

main();
