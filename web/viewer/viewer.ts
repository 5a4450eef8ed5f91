// The viewer as the app sees it: the viewport plus the hair, mesh and debug layers, driven by display settings.
import * as THREE from 'three';
import type { LoadResult, TubeResult } from '../core/groomService';
import type { StrandBuffers } from '../core/session';
import type { DisplaySettings, PreviewTimes } from './displayTypes';
import { DebugLayerSet, mergeFields, mergeTubeFields } from './debugLayers';
import { EducationLayers } from './educationLayers';
import { FractureLayer } from './fractureLayer';
import { HairView, SOFTWARE_STRAND_CAP, type ExpandedInfo } from './hairView';
import { readTubeExpansions, type TubeExpansion } from '../core/expansion';
import { MeshLayer } from './meshLayer';
import { attachPicking } from './picking';
import { Viewport } from './scene';
import type { StrandTexture } from './strandColors';

export class Viewer {
  readonly viewport: Viewport;
  readonly hair: HairView;
  readonly mesh = new MeshLayer();
  readonly debug = new DebugLayerSet();
  readonly fracture = new FractureLayer();
  /** The education mode's layers (educationLayers.ts); shown instead of the rest while a step is on. */
  readonly education = new EducationLayers();
  private educationView: { hair: boolean } | null = null;
  private vertexTube: Uint32Array | null = null;
  private framed = false;
  /** Bumped by each setHair and setMesh (a sliced hair build finishing late must not touch the newer state). */
  private hairToken = 0;

  constructor(container: HTMLElement, private display: DisplaySettings, onPick: (tube: number) => void) {
    this.viewport = new Viewport(container);
    this.hair = new HairView(display);
    if (this.viewport.isSoftwareRenderer()) {
      this.hair.strandCap = SOFTWARE_STRAND_CAP;
      this.hair.expandOnCpu = true;  // its "GPU" is this CPU, slower at the shader than at the loop (cpuExpand.ts)
      // A preview's CPU expansion puts up the strands of a first frame first, and the rest fills in as frames.
      this.hair.firstFrameSegments = () => this.viewport.segmentsPerFrame;
      this.hair.onLinesGrew = (drawnUpTo) => this.viewport.linesGrew(drawnUpTo);
    }
    this.viewport.progressiveLines = () => this.hair.lines;
    const gl = this.viewport.renderer.getContext();
    if (typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext) {
      this.hair.setGpu({ gl, resetState: () => this.viewport.renderer.resetState() });
    }
    this.viewport.content.add(this.mesh.group, this.hair.group, this.debug.group, this.fracture.group, this.education.group);
    this.viewport.onResize((_w, h) => this.hair.setViewportHeight(h));
    attachPicking(this.viewport.renderer.domElement, this.viewport.camera,
      () => ({ mesh: this.mesh.mesh, vertexTube: this.vertexTube }), onPick);
    this.applyDisplay();
  }

  /** A new mesh: show it, drop the old hair and debug layers, frame on the next hair (or the mesh). */
  setMesh(mesh: LoadResult['mesh']): void {
    this.vertexTube = mesh.vertexTube;
    this.hairToken++;
    this.viewport.refinementPaused = false;
    this.mesh.setMesh(mesh);
    this.hair.setBuffers(null);
    this.debug.clear();
    this.fracture.clear();
    this.framed = false;
    const sphere = this.mesh.boundingSphere();
    if (sphere) this.viewport.frame(sphere);
    this.applyDisplay();
  }

  /**
   * Hair (complete or partial). The first hair of a mesh frames the view. A big groom's lines are built between
   * frames (HairView.setBuffersInSlices): the previous hair stays until they are up.
   */
  /** Resolves true when this hair is up, false when newer hair or a new mesh came first. */
  setHair(buffers: StrandBuffers): Promise<boolean> {
    const token = ++this.hairToken;
    this.viewport.refinementPaused = false;  // a preview still in its slices is dropped
    return this.hair.setBuffersInSlices(buffers).then(() => {
      if (token !== this.hairToken) return false; // newer hair or a new mesh came meanwhile
      this.debug.setStrands(buffers);
      if (!this.framed) {
        const sphere = this.hair.boundingSphere();
        const meshSphere = this.mesh.boundingSphere();
        if (sphere && meshSphere) sphere.union(meshSphere);
        if (sphere) { this.viewport.frame(sphere); this.framed = true; }
      }
      this.applyDisplay();
      return true;
    });
  }

  /**
   * A restyle of the hair on screen, or new strands of its layout, from their descriptions (per tube, in tube
   * order; docs/method.md §12d), expanded on the GPU. Null when it cannot be (HairView.showExpanded); the exact
   * hair follows either way.
   */
  async previewHair(tubes: readonly Uint32Array[], times: PreviewTimes): Promise<ExpandedInfo | null> {
    let sets: TubeExpansion[];
    try {
      sets = tubes.flatMap((words) => readTubeExpansions(words));
    } catch {
      return null;  // damaged words: the exact strands are on their way
    }
    const token = ++this.hairToken;  // the follow-up of an older hair's sliced build is dropped
    this.viewport.refinementPaused = true;  // the old hair's progressive frames would take the slices' time
    let info: ExpandedInfo | null;
    try {
      info = await this.hair.showExpanded(sets, times);
    } finally {
      if (token === this.hairToken) this.viewport.refinementPaused = false;
    }
    if (!info || token !== this.hairToken) return null;
    this.viewport.requestRender();
    return info;
  }

  /** While a groom runs, a software rasterizer's progressive frames of the hair on screen wait (Viewport.groomRunning). */
  setGroomRunning(running: boolean): void {
    this.viewport.groomRunning = running;
  }

  get showingPreview(): boolean {
    return this.hair.showingExpanded;
  }

  setTubeDebug(tubes: TubeResult[], vertexCount: number): void {
    this.debug.setTubes(tubes);
    this.fracture.setTubes(tubes);
    const fields = tubes.flatMap((t) => (t.debug?.field ? [{ tube: t.tube, values: t.debug.field, start: t.debug.vertexStart ?? 0 }] : []));
    this.mesh.setField(this.vertexTube && this.vertexTube.length === vertexCount
      ? mergeTubeFields(fields, this.vertexTube)
      : mergeFields(fields.map((f) => f.values), vertexCount, fields.map((f) => f.start)));
    this.applyDisplay();
  }

  /** The texture strands sample at their root UV (colour source 'texture'); null removes it. */
  setTexture(texture: StrandTexture | null): void {
    this.hair.setTexture(texture);
    this.viewport.requestRender();
  }

  setSelected(tube: number): void {
    this.mesh.setSelected(tube);
    this.viewport.requestRender();
  }

  applyDisplay(): void {
    const d = this.display;
    this.hair.apply();
    this.mesh.setDisplay(d.mesh, d.fieldColors);
    this.debug.setVisibility(d);
    this.fracture.setVisibility(d);
    // Education mode hides the mesh and overlays (and the hair, unless the step shows it); the display settings
    // are never touched, so leaving the mode shows exactly what they say.
    const edu = this.educationView;
    this.hair.group.visible = !edu || edu.hair;
    this.mesh.group.visible = this.debug.group.visible = this.fracture.group.visible = !edu;
    this.education.group.visible = !!edu;
    this.viewport.requestRender();
  }

  /** Education mode on (hair: whether the step keeps the hair on screen) or off (null). */
  setEducationView(view: { hair: boolean } | null): void {
    this.educationView = view;
    this.applyDisplay();
  }

  frameAll(): void {
    const sphere = this.hair.boundingSphere() ?? this.mesh.boundingSphere();
    if (sphere) this.viewport.frame(sphere);
  }

  dispose(): void {
    this.hair.dispose();
    this.fracture.dispose();
    this.mesh.clear();
    this.viewport.dispose();
  }
}

export { THREE };
