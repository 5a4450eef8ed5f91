// window.hairtubes — the page's automation contract (end-to-end tests, benchmarks and scripts rely on it).
//
//   window.hairtubes = {
//     state: { params: GroomParams, display: DisplaySettings },   // live objects; change them through setParams
//     stats: {                                                    // the last completed groom, or null
//       tubes: number,            // tubes in the mesh
//       groomedTubes: number,     // tubes that got strands
//       strands: number,
//       points: number,
//       errors: Array<{ tube: number, code: string, message: string }>,  // skipped/failed/crashed tubes
//       ms: { operators, field, rings, strands, buffers, wall },   // stage ms summed over tubes; wall = request→hair
//       checksum: string,         // 'fnv1a32:xxxxxxxx', the merged GroomResult.stats.checksum (= CLI --stats)
//       display: { path: 'gpu'|'cpu', transferBytes, preview },  // 'gpu': this restyle was first drawn from its
//                                 // descriptions on the GPU (docs/method.md §12d), preview = { ms (groom start →
//                                 // on screen), transferBytes, strands, points, uploadBytes, gpuMs, on,
//                                 // firstStrands (on screen at ms; the rest of a software frame's CPU
//                                 // expansion follows between frames) }, else null;
//                                 // transferBytes: what the workers posted for the groom, descriptions included
//     } | null,
//     ready(): Promise<stats>,    // resolves when the current groom completes (including one a param change or a
//                                 // mesh being opened started; at startup: the first mesh's groom)
//     setParams(patch): Promise<stats>,            // patch GroomParams (nested objects replaced whole) and regroom
//     loadSample(id): Promise<stats>,              // id from public/samples/manifest.json
//     loadFile(name, bytes: Uint8Array): Promise<stats>,  // as if dropped; rejects with the message for a bad file
//                                                  // (a .png/.jpg/.jpeg/.webp is the open mesh's texture: colorSource 'texture')
//     setDisplay(patch): void,                     // patch DisplaySettings (viewer only, never regrooms), e.g.
//                                                  // { colorSource: 'gradient'|'mesh'|'texture'|'clump', fracturePattern, subTubes }
//     loadUrl(url): Promise<stats>,                // an https mesh URL (rejects with the CORS/network/HTTP message)
//     link(): string,                              // the share link of the current state (what Copy link copies)
//     openLink(hash): Promise<stats>,              // apply a link's fragment ('#s=2.…' or a v1 '#g=…') in place
//     exportFile(kind): Promise<string>,           // download an export as the File → Export buttons do; kind:
//                                                  // 'usda'|'hair'|'obj'|'json'|'guides'|'subtubes'|'style';
//                                                  // resolves with the file name once the download started
//     setCamera({position, target, fov?}): void,   // as a link sets it
//     select(tube): void,                          // select a tube (-1: none), as a click would
//     report: ValidationReport | null,             // of the loaded mesh (tube classes: the last groom's)
//     version: string,                             // app version + core version
//     education: {                                 // the step-through of the method (app/educationSetup.ts)
//       step: 'off'|'a'|'b'|'c'|'d'|'e'|'f'|'fig3'|'fig5',  // the step shown; 'off' = the mode is closed
//       setStep(step): Promise<void>,              // show a step ('off' leaves); resolves after the groom the step
//                                                  // needs is done (steps set field 'fiedler', fig3 also geodesic;
//                                                  // 'off' restores the user's values); rejects for an unknown step
//       steps: string[],                           // every step, 'off' first, in teaching order
//     },
//     gpuCheck(): Promise<GpuCheck>,               // regrooms the current state with each tube's expansion description
//                                                  // (docs/method.md §12c), expands every point on the GPU (WebGL2
//                                                  // transform feedback) and compares with the core's strands:
//                                                  // { points, strands, explicitStrands, maxError, maxTError,
//                                                  //   diagonal, descriptionBytes, strandBytes, ms }; rejects without WebGL2
//     debug: {                                     // test facilities (the e2e's worker faults); the app never calls them
//       abortOnTube(tube | null): void,            // the next groom of this tube aborts its worker's core for real
//                                                  // (a wasm abort); one abort per call; null disarms; throws for a
//                                                  // tube the loaded mesh does not have
//       workers(): Array<{ slot, replacements, dead, busyTube, tubes, parts }>,  // the pool's workers now (tubes: its share; parts: of split tubes)
//       hair(): { strands, points, checksum } | null,  // the hair on screen (after a crash: with the crashed tube's
//                                                  // previous hair), checksum as in stats
//       expandOn('gpu'|'cpu'|'auto'|'off'): void,  // where previews are expanded (auto: the CPU on a software
//                                                  // rasterizer, else the shader); off: no previews
//       previews(): Array<preview & { jobId, at }>,  // the last 100 previews shown (stats.display.preview's
//                                                  // fields; at: performance.now() when it was up)
//       keepPreviews(on: boolean): void,           // read each preview's points back and keep the last one
//       previewCheck(): PreviewCheck | null,       // the kept preview against the exact hair now on screen
//                                                  // (the same strands): { points, strands, maxError, maxTError,
//                                                  // diagonal }; null when no preview was kept
//     },
//   }
//
// All promises resolve with the same stats object as `stats` (null if no mesh is loaded). A rejected setParams
// (invalid parameters) or loadFile (bad file) leaves the previous mesh, settings and hair in place.
import { positionsChecksum } from '../../core/checksum';
import type { GroomService, WorkerInfo } from '../../core/groomService';
import type { GroomParams, GroomParamsPatch, ValidationReport } from '../../core/session';
import type { AutomationStats, DisplayPreview } from '../state/buffers';
import type { GroomController } from '../state/controller';
import type { EducationStep, LinkCamera } from '../link/linkSchema';
import type { AppState, DisplaySettings } from '../state/state';
import type { AppActions } from './actions';
import { withGroomClasses } from './reportPanel';
import { readTubeExpansions } from '../../core/expansion';
import { createGpuExpander } from '../../viewer/gpuExpand';
import type { HairView } from '../../viewer/hairView';

export interface EducationAutomation {
  readonly step: EducationStep;
  setStep(step: EducationStep): Promise<void>;
  readonly steps: readonly EducationStep[];
}

/** window.hairtubes.debug: test facilities (README), never used by the app itself. */
export interface DebugAutomation {
  abortOnTube(tube: number | null): void;
  workers(): WorkerInfo[];
  hair(): { strands: number; points: number; checksum: string } | null;
  expandOn(where: 'gpu' | 'cpu' | 'auto' | 'off'): void;
  previews(): Array<DisplayPreview & { jobId: number; at: number }>;
  keepPreviews(on: boolean): void;
  previewCheck(): PreviewCheck | null;
}

/** window.hairtubes.debug.previewCheck(): the last GPU preview read back, against the exact hair of its groom. */
export interface PreviewCheck {
  points: number;
  strands: number;
  /** Largest coordinate difference, preview against the core (mesh units), and in t. */
  maxError: number;
  maxTError: number;
  /** Bounding-box diagonal of the compared core points. */
  diagonal: number;
}

/** window.hairtubes.gpuCheck(): the GPU expansion of the current groom against the core's strands. */
export interface GpuCheck {
  /** Points expanded and compared. */
  points: number;
  strands: number;
  /** Strands that came as points (strays, projected outer strands, cards, fractured tubes). */
  explicitStrands: number;
  /** Largest coordinate difference, GPU against the core (mesh units). */
  maxError: number;
  /** Largest difference in t. */
  maxTError: number;
  /** The groom's bounding-box diagonal (of the core's points). */
  diagonal: number;
  /** Bytes of the descriptions, against strandBytes of positions, t and width. */
  descriptionBytes: number;
  strandBytes: number;
  /** Milliseconds of the GPU expansion (upload, transform feedback, read back). */
  ms: number;
}

export interface HairtubesAutomation {
  readonly state: { params: GroomParams; display: DisplaySettings };
  readonly stats: AutomationStats | null;
  ready(): Promise<AutomationStats | null>;
  setParams(patch: GroomParamsPatch): Promise<AutomationStats | null>;
  loadSample(id: string): Promise<AutomationStats | null>;
  loadFile(name: string, bytes: Uint8Array): Promise<AutomationStats | null>;
  loadUrl(url: string): Promise<AutomationStats | null>;
  link(): string;
  openLink(hash: string): Promise<AutomationStats | null>;
  exportFile(kind: string): Promise<string>;
  setCamera(camera: LinkCamera): void;
  setDisplay(patch: Partial<DisplaySettings>): void;
  select(tube: number): void;
  readonly report: ValidationReport | null;
  readonly version: string;
  readonly education: EducationAutomation;
  readonly debug: DebugAutomation;
  gpuCheck(): Promise<GpuCheck>;
}

declare global {
  interface Window {
    hairtubes?: HairtubesAutomation;
  }
}

export interface AutomationExtras {
  state: AppState;
  controller: Pick<GroomController, 'last' | 'loaded'> & Partial<Pick<GroomController, 'previewLog' | 'previewsOn'>>;
  education: EducationAutomation;
  version: string;
  /** The pool behind the controller (debug facilities). */
  service?: Pick<GroomService, 'debugAbortOnTube' | 'workers' | 'groom'>;
  /** The hair view (debug.expandOn, debug.keepPreviews, debug.previewCheck). */
  hair?: Pick<HairView, 'keepExpanded' | 'kept' | 'expandOnCpu'>;
}

/** window.hairtubes from the app's actions (the ones the panel uses) plus read-only views of the state. */
export function createAutomation(actions: AppActions, { state, controller, education, version, service, hair }: AutomationExtras): HairtubesAutomation {
  const software = hair?.expandOnCpu ?? false;  // the viewer's choice for this renderer
  const debug: DebugAutomation = {
    abortOnTube(tube) {
      if (!service?.debugAbortOnTube) throw new Error('debug.abortOnTube: this groom service cannot abort on request');
      service.debugAbortOnTube(tube);
    },
    workers: () => service?.workers?.() ?? [],
    hair() {
      const buffers = controller.last?.buffers;
      if (!buffers) return null;
      return { strands: Math.max(0, buffers.offsets.length - 1), points: buffers.positions.length / 3, checksum: positionsChecksum(buffers.positions) };
    },
    expandOn(where) {
      if (!hair) throw new Error('debug.expandOn: no hair view');
      if (where !== 'gpu' && where !== 'cpu' && where !== 'auto' && where !== 'off') throw new Error(`debug.expandOn: 'gpu', 'cpu', 'auto' or 'off', got ${String(where)}`);
      if (controller.previewsOn !== undefined) controller.previewsOn = where !== 'off';
      if (where !== 'off') hair.expandOnCpu = where === 'auto' ? software : where === 'cpu';
    },
    previews: () => (controller.previewLog ?? []).map((p) => ({ ...p })),
    keepPreviews(on) {
      if (!hair) throw new Error('debug.keepPreviews: no hair view');
      hair.keepExpanded = on === true;
      if (!hair.keepExpanded) hair.kept = null;
    },
    previewCheck() {
      const kept = hair?.kept;
      const exact = controller.last?.buffers;
      if (!kept || !exact) return null;
      const check: PreviewCheck = { points: kept.point.length, strands: kept.strands, maxError: 0, maxTError: 0, diagonal: 0 };
      const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      kept.point.forEach((p, v) => {
        if (p >= exact.t.length) throw new Error('debug.previewCheck: the hair on screen is not the preview\'s groom');
        for (let d = 0; d < 3; d++) {
          const want = exact.positions[3 * p + d];
          check.maxError = Math.max(check.maxError, Math.abs(kept.positions[3 * v + d] - want));
          lo[d] = Math.min(lo[d], want);
          hi[d] = Math.max(hi[d], want);
        }
        check.maxTError = Math.max(check.maxTError, Math.abs(kept.t[v] - exact.t[p]));
      });
      check.diagonal = check.points > 0 ? Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0;
      return check;
    },
  };
  async function gpuCheck(): Promise<GpuCheck> {
    await actions.ready();
    if (!service?.groom) throw new Error('gpuCheck: no groom service');
    // The current parameters again (every stage cached: a restyle), with the descriptions.
    const result = await service.groom({}, {}, { expansion: true }).done;
    if (result.cancelled) throw new Error('gpuCheck: a newer groom superseded the check');
    const expander = createGpuExpander();
    if (!expander) throw new Error('gpuCheck: this page has no WebGL2');
    const check: GpuCheck = { points: 0, strands: 0, explicitStrands: 0, maxError: 0, maxTError: 0, diagonal: 0, descriptionBytes: 0, strandBytes: 0, ms: 0 };
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    try {
      for (const tube of result.tubes) {
        const cpu = tube.buffers;
        if (!cpu || !tube.expansion) continue;
        check.descriptionBytes += tube.expansion.byteLength;
        check.strandBytes += cpu.positions.byteLength + cpu.t.byteLength + cpu.width.byteLength;
        let at = 0;
        for (const e of readTubeExpansions(tube.expansion)) {
          const t0 = performance.now();
          const gpu = expander.expand(e);
          check.ms += performance.now() - t0;
          for (let k = 0; k < gpu.positions.length; k++) {
            const want = cpu.positions[at * 3 + k];
            check.maxError = Math.max(check.maxError, Math.abs(gpu.positions[k] - want));
            lo[k % 3] = Math.min(lo[k % 3], want);
            hi[k % 3] = Math.max(hi[k % 3], want);
          }
          for (let k = 0; k < gpu.t.length; k++) check.maxTError = Math.max(check.maxTError, Math.abs(gpu.t[k] - cpu.t[at + k]));
          check.explicitStrands += e.explicitStrands.length;
          check.points += e.strands * e.points;
          check.strands += e.strands;
          at += e.strands * e.points;
        }
        if (at * 3 !== cpu.positions.length) throw new Error(`gpuCheck: tube ${tube.tube}: its descriptions cover ${at} of ${cpu.positions.length / 3} points`);
      }
    } finally {
      expander.dispose();
    }
    check.diagonal = check.points > 0 ? Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0;
    return check;
  }
  return {
    education,
    debug,
    gpuCheck,
    state: { params: state.params, display: state.display },
    get stats() { return controller.last?.stats ?? null; },
    ready: () => actions.ready(),
    setParams: (patch) => actions.setParams(patch),
    loadSample: (id) => actions.loadSample(id),
    loadFile: (name, bytes) => actions.openFile(name, bytes),
    loadUrl: (url) => actions.openUrl(url),
    link: () => actions.link(),
    openLink: (hash) => actions.openLinkFragment(hash),
    exportFile: (kind) => actions.exportFile(kind),
    setCamera: (camera) => actions.setCamera(camera),
    setDisplay: (patch) => actions.setDisplay(patch),
    select: (tube) => actions.select(tube),
    // The groom's tube classes once there is one (the load-time report can only guess cards and closed tips).
    get report() {
      const loaded = controller.loaded;
      return loaded ? withGroomClasses(loaded.report, controller.last?.result.stats.tubes ?? []) : null;
    },
    version,
  };
}

export function installAutomation(api: HairtubesAutomation): void {
  Object.defineProperty(window, 'hairtubes', { value: api, configurable: true, enumerable: true, writable: false });
}
