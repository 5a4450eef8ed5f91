// The viewport: renderer, camera, orbit controls, a three-point light for the mesh, resize, framing on the groom's
// bounding sphere, and a render-on-demand loop (a still view costs nothing; the frame rate readout counts frames
// actually drawn while something moves).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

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

  constructor(readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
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
    const gl = this.renderer.getContext();
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
    return /swiftshader|llvmpipe|software|softpipe/i.test(name);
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
    if (!this.needsRender) return;
    this.needsRender = false;
    for (const listener of this.beforeRender) listener();
    this.renderer.render(this.scene, this.camera);
    this.frameTimes.push(performance.now());
  };
}
