// The viewport: renderer, camera, orbit controls, a three-point light for the mesh, resize, framing on the groom's
// bounding sphere, and a render-on-demand loop (a still view costs nothing; the frame rate readout counts frames
// actually drawn while something moves).
// On a software rasterizer (SwiftShader, llvmpipe) a frame of many lines takes seconds, and the page's main thread
// waits for it (the compositor reads the canvas back). There the hair lines are drawn progressively: the first
// frame draws the scene with the first SOFTWARE_SEGMENTS_PER_FRAME segments, each next frame adds as many on top
// of the kept drawing buffer, until all are drawn. Strands are in display-subset rank order (a stable random
// subset), so the picture fills in evenly rather than tube by tube.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

/**
 * Line segments a software rasterizer draws in the first progressive frame. Measured in headless Chromium on
 * SwiftShader (2 cores, antialiasing off): 25,000 segments in 57 ms, 50,000 in 132 ms; with antialiasing about
 * 2.5× that. Later frames scale it to PROGRESSIVE_FRAME_MS from the time the last one took (a busy machine
 * draws fewer per frame).
 */
export const SOFTWARE_SEGMENTS_PER_FRAME = 20_000;
/** What one progressive frame should cost on the main thread (the compositor waits for the rasterizer). */
export const PROGRESSIVE_FRAME_MS = 50;
/**
 * While a groom runs, a progressive frame at most this often (a fifth of the rasterizer's time at
 * PROGRESSIVE_FRAME_MS a frame): the hair on screen still fills in, the workers keep most of the CPU.
 */
export const GROOMING_FRAME_GAP_MS = 250;
const MIN_SEGMENTS_PER_FRAME = 1_000;
const MAX_SEGMENTS_PER_FRAME = 200_000;

/** Whether a WebGL renderer name is a software rasterizer's. */
export function isSoftwareRendererName(name: string): boolean {
  return /swiftshader|llvmpipe|software|softpipe/i.test(name);
}

/** The renderer name a fresh WebGL2 context reports (asked before the real one exists: antialiasing depends on it). */
function probeRendererName(): string {
  const canvas = document.createElement('canvas');
  const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
  if (!gl) return '';
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return name;
}

/** What the progressive frames still have to draw of the lines on screen (index elements). */
interface Refinement {
  lines: THREE.LineSegments;
  /** The draw range the owner set (restored after every frame). */
  start: number;
  count: number;
  next: number;
  end: number;
}

export class Viewport {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  /** Everything the groom puts on screen (mesh, strands, debug); framed on load. */
  readonly content = new THREE.Group();
  private needsRender = true;
  private frameTimes: number[] = [];
  private resizeListeners: Array<(w: number, h: number) => void> = [];
  private sized = false;
  private beforeRender: Array<() => void> = [];
  private running = true;
  /** A software rasterizer: no antialiasing, pixel ratio 1, lines drawn progressively. */
  readonly software: boolean;
  /** The lines to draw progressively on a software rasterizer (the fast strands), or null. */
  progressiveLines: (() => THREE.LineSegments | null) | null = null;
  /** Segments per progressive frame (SOFTWARE_SEGMENTS_PER_FRAME at first, then fitted to PROGRESSIVE_FRAME_MS). */
  segmentsPerFrame = SOFTWARE_SEGMENTS_PER_FRAME;
  private refinement: Refinement | null = null;
  /**
   * While set, progressive frames wait (a frame asked for still draws): the page's main thread is computing new
   * lines in slices (a restyle's preview), and each software frame between them cost it 50–200 ms.
   */
  refinementPaused = false;
  /**
   * While set, progressive frames come at most every GROOMING_FRAME_GAP_MS: a groom is running in the workers,
   * and the rasterizer shares the CPU with them (on two cores a frizz restyle of the sample at 4000 hairs per tube
   * drew ~15 progressive frames, 300 ms of the rasterizer's time, and each held the main thread in the canvas
   * readback). Asked frames still draw at once (a camera move, new hair).
   */
  groomRunning = false;
  /** A progressive frame waited: the gap to the next one is not its cost (fitBudget skips it). */
  private refinementWaited = false;
  /** When the last progressive frame was issued (its cost shows as the gap to the next animation frame). */
  private progressiveAt = 0;
  /** The progressive lines the last whole frame drew (from the start of their draw range), or null. */
  private drawnLines: THREE.LineSegments | null = null;

  constructor(readonly container: HTMLElement) {
    this.software = isSoftwareRendererName(probeRendererName());
    // Software: 4× multisampling costs 2.5× per line, and the kept drawing buffer is what the next frame adds to.
    this.renderer = new THREE.WebGLRenderer({
      antialias: !this.software, preserveDrawingBuffer: this.software, powerPreference: 'high-performance',
    });
    this.renderer.setPixelRatio(this.software ? 1 : Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x1b1d21, 1);
    this.renderer.domElement.className = 'viewport-canvas';
    container.append(this.renderer.domElement);

    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
    this.camera.position.set(0, 1.2, 4);

    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.12;
    this.controls.addEventListener('change', () => this.requestRender());
    // A finished orbit/zoom is part of the groom's link (debounced by the URL sync).
    this.controls.addEventListener('end', () => this.onCameraEnd?.());

    // Three-point light: warm key, cool fill, bright rim from behind; a hemisphere for the shadows' floor.
    const key = new THREE.DirectionalLight(0xfff2e0, 2.2);
    key.position.set(3, 4, 3);
    const fill = new THREE.DirectionalLight(0xb8c8ff, 0.8);
    fill.position.set(-4, 1.5, 2);
    const rim = new THREE.DirectionalLight(0xffffff, 1.4);
    rim.position.set(0, 3, -5);
    const hemi = new THREE.HemisphereLight(0x9aa4b8, 0x24211e, 0.6);
    // Lights follow the camera so the groom is lit from the viewer's side whichever way it is turned.
    this.camera.add(key, fill, rim);
    this.scene.add(this.camera, hemi, this.content);

    const observer = new ResizeObserver(() => this.resize());
    observer.observe(container);
    this.resize();
    this.loop();
  }

  onResize(listener: (w: number, h: number) => void): void {
    this.resizeListeners.push(listener);
    const size = this.renderer.getSize(new THREE.Vector2());
    listener(size.x, size.y * this.renderer.getPixelRatio());
  }

  onBeforeRender(listener: () => void): void {
    this.beforeRender.push(listener);
  }

  resize(): void {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    // The observer also fires for layout changes that keep the size: reallocating the drawing buffer is not free.
    const now = this.renderer.getSize(new THREE.Vector2());
    if (now.x === w && now.y === h && this.sized) return;
    this.sized = true;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    for (const listener of this.resizeListeners) listener(w, h * this.renderer.getPixelRatio());
    this.requestRender();
  }

  requestRender(): void {
    this.needsRender = true;
  }

  /** Frames drawn per second over the last second (0 when the view is still). */
  fps(): number {
    const now = performance.now();
    this.frameTimes = this.frameTimes.filter((t) => now - t < 1000);
    return this.frameTimes.length;
  }

  /** Called when the user finishes moving the camera. */
  onCameraEnd: (() => void) | null = null;

  /** The camera as a link carries it (6 significant digits: a view, not geometry). */
  getCamera(): { position: [number, number, number]; target: [number, number, number]; fov: number } {
    const r = (x: number): number => Number(x.toPrecision(6));
    const p = this.camera.position, t = this.controls.target;
    return { position: [r(p.x), r(p.y), r(p.z)], target: [r(t.x), r(t.y), r(t.z)], fov: r(this.camera.fov) };
  }

  /** Put the camera where a link had it (values already validated as finite). */
  setCamera(c: { position: readonly number[]; target: readonly number[]; fov?: number }): void {
    this.camera.position.set(c.position[0], c.position[1], c.position[2]);
    this.controls.target.set(c.target[0], c.target[1], c.target[2]);
    if (c.fov !== undefined) this.camera.fov = c.fov;
    const distance = this.camera.position.distanceTo(this.controls.target);
    if (distance > 0) {
      this.camera.near = distance / 1000;
      this.camera.far = distance * 100;
    }
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.requestRender();
  }

  /** Point the camera at a bounding sphere so it fills the view. */
  frame(sphere: THREE.Sphere): void {
    if (!Number.isFinite(sphere.radius) || sphere.radius <= 0) return;
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const fit = Math.max(1, 1 / this.camera.aspect);
    const distance = (sphere.radius / Math.sin(fov / 2)) * 1.15 * fit;
    const direction = new THREE.Vector3(0.35, 0.25, 1).normalize();
    this.camera.position.copy(sphere.center).addScaledVector(direction, distance);
    this.camera.near = Math.max(distance / 1000, sphere.radius / 500);
    this.camera.far = distance + sphere.radius * 20;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(sphere.center);
    this.controls.update();
    this.requestRender();
  }

  /**
   * True when WebGL runs on a software rasterizer (SwiftShader, llvmpipe): there, instanced ribbons for a
   * full groom take tens of seconds per frame, so the app starts in the line mode instead.
   */
  isSoftwareRenderer(): boolean {
    return this.software;
  }

  /**
   * The progressive lines' draw range now goes past `drawnUpTo` index entries, which the picture has (the rest of
   * a preview's CPU expansion came in): the rest is added by progressive frames over the kept picture, no whole
   * frame drawn again. Lines no frame has drawn yet, or another picture asked for, are left to that frame.
   */
  linesGrew(drawnUpTo: number): void {
    const lines = this.software && !this.needsRender ? this.progressiveLines?.() ?? null : null;
    const range = lines && lines.visible ? drawnRange(lines) : null;
    if (!lines || !range || drawnUpTo >= range.count) return;
    const r = this.refinement;
    if (r && r.lines === lines && r.start === range.start) {
      r.count = range.owner;
      r.end = range.start + range.count;
      return;
    }
    if (r || this.drawnLines !== lines) return;  // another picture is being drawn, or these were never drawn
    this.refinement = { lines, start: range.start, count: range.owner, next: range.start + drawnUpTo - (drawnUpTo % 2), end: range.start + range.count };
  }

  /** Whether progressive frames are still adding lines (the picture is not complete yet). */
  get refining(): boolean {
    return this.refinement !== null;
  }

  dispose(): void {
    this.running = false;
    this.controls.dispose();
    this.renderer.dispose();
  }

  private loop = (): void => {
    if (!this.running) return;
    requestAnimationFrame(this.loop);
    if (this.controls.update()) this.needsRender = true;
    if (this.needsRender) {
      this.needsRender = false;
      for (const listener of this.beforeRender) listener();
      this.renderFirst();
    } else if (this.refinement && !this.refinementPaused &&
               !(this.groomRunning && performance.now() - this.progressiveAt < GROOMING_FRAME_GAP_MS)) {
      if (!this.refinementWaited) this.fitBudget(performance.now() - this.progressiveAt);
      this.refinementWaited = false;
      this.renderNext(this.refinement);
    } else {
      if (this.refinement) this.refinementWaited = true;
      return;
    }
    this.frameTimes.push(performance.now());
    if (this.refinement) this.progressiveAt = performance.now();
  };

  /** Scale the segments per frame so a frame costs about PROGRESSIVE_FRAME_MS (at most ×2 or ÷2 per frame). */
  private fitBudget(lastFrameMs: number): void {
    if (!(lastFrameMs > 0)) return;
    const factor = Math.min(2, Math.max(0.5, PROGRESSIVE_FRAME_MS / lastFrameMs));
    this.segmentsPerFrame = Math.round(Math.min(MAX_SEGMENTS_PER_FRAME, Math.max(MIN_SEGMENTS_PER_FRAME, this.segmentsPerFrame * factor)));
  }

  /** A whole frame; with too many lines for one software frame, the scene with their first part only. */
  private renderFirst(): void {
    this.refinement = null;
    const lines = this.software ? this.progressiveLines?.() ?? null : null;
    const range = lines && lines.visible ? drawnRange(lines) : null;
    this.drawnLines = range ? lines : null;
    const budget = 2 * Math.max(1, Math.floor(this.segmentsPerFrame));
    if (!lines || !range || range.count <= budget) {
      this.renderer.render(this.scene, this.camera);
      return;
    }
    // Translucent layers blend over the hair: they are drawn with its last part.
    const hidden = this.hide((o) => isTranslucent(o));
    lines.geometry.setDrawRange(range.start, budget);
    this.renderer.render(this.scene, this.camera);
    lines.geometry.setDrawRange(range.start, range.owner);
    this.show(hidden);
    this.refinement = { lines, start: range.start, count: range.owner, next: range.start + budget, end: range.start + range.count };
  }

  /** The next part of the lines, on top of the kept picture (nothing else redrawn but translucent layers, last). */
  private renderNext(r: Refinement): void {
    const g = r.lines.geometry;
    // The owner changed the lines (display %, new hair) without asking for a frame: start over.
    if (!r.lines.parent || !r.lines.visible || g.drawRange.start !== r.start || g.drawRange.count !== r.count) {
      this.renderFirst();
      return;
    }
    const count = Math.min(2 * Math.max(1, Math.floor(this.segmentsPerFrame)), r.end - r.next);
    const last = r.next + count >= r.end;
    const hidden = this.hide((o) => o !== r.lines && !(last && isTranslucent(o)));
    g.setDrawRange(r.next, count);
    this.renderer.autoClear = false;
    try {
      this.renderer.render(this.scene, this.camera);
    } finally {
      this.renderer.autoClear = true;
      g.setDrawRange(r.start, r.count);
      this.show(hidden);
    }
    r.next += count;
    if (last) this.refinement = null;
  }

  /** Hide the visible drawables of the content that `pick` selects; returns them for show(). */
  private hide(pick: (o: THREE.Object3D) => boolean): THREE.Object3D[] {
    const hidden: THREE.Object3D[] = [];
    this.content.traverseVisible((o) => {
      if (isDrawable(o) && pick(o)) hidden.push(o);
    });
    for (const o of hidden) o.visible = false;
    return hidden;
  }

  private show(hidden: THREE.Object3D[]): void {
    for (const o of hidden) o.visible = true;
  }
}

function isDrawable(o: THREE.Object3D): o is THREE.Mesh | THREE.Line | THREE.Points {
  return (o as THREE.Mesh).isMesh === true || (o as THREE.Line).isLine === true || (o as THREE.Points).isPoints === true;
}

function isTranslucent(o: THREE.Object3D): boolean {
  if (!isDrawable(o)) return false;
  const m = o.material;
  return Array.isArray(m) ? m.some((x) => x.transparent) : m.transparent;
}

/** The index elements a line object draws: its draw range clipped to its index (owner: the range's own count). */
function drawnRange(lines: THREE.LineSegments): { start: number; count: number; owner: number } | null {
  const g = lines.geometry;
  const total = g.index ? g.index.count : g.getAttribute('position')?.count ?? 0;
  const start = Math.max(0, g.drawRange.start);
  const count = Math.max(0, Math.min(total, start + g.drawRange.count) - start);
  return count > 0 ? { start, count: count - (count % 2), owner: g.drawRange.count } : null;
}
