// The hair on screen: one groom's merged strand buffers, drawn by the fast (lines) or shaded (ribbons) renderer.
// A new groom replaces the old one only when its buffers arrive, so the previous hair stays visible meanwhile.
// Only the active mode's renderer exists (built on switch); both use the same per-strand hashes and the same
// per-point colour bytes (strandColors.ts), which are rebuilt only when the buffers, the colour source or the
// texture change — never for a root/tip colour drag (uniforms).
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import type { ColorSource, DisplaySettings, PreviewTimes } from './displayTypes';
import { boxSphere, boxSteps } from './bounds';
import { prefixCount, rankByHash, strandHashes } from './displaySubset';
import { applyShading, colorShading, pointColorBytes, resolveStrandColors, type StrandTexture } from './strandColors';
import { macrotask } from '../core/macrotask';
import { createFastStrands, fastStrandMaterial, fastStrandsIndexSteps, type FastIndex, type FastStrands } from './strandsFast';
import { createShadedStrands, type ShadedStrands } from './strandsShaded';
import { isPeriodicStrand, STRAND_STRAY } from '../io/strandData';
import type { TubeExpansion } from '../core/expansion';
import {
  gatherDisplayVerticesSteps, GpuDisplayExpander, packDisplaySetsSteps, retimeDisplayVertices, runSteps, setStrandStarts, strandsWithin,
  type DisplayPack, type DisplayTargets, type DisplayVertices,
} from './gpuStrands';
import { expandVerticesOnCpuSteps } from './cpuExpand';
import { shownStrandBuffers } from './previewRibbons';

/** Points from which setBuffersInSlices builds between frames (the sample groom at 1000 hairs is 1.9 M). */
export const SLICED_POINTS = 4_000_000;

/**
 * The most strands a software rasterizer (SwiftShader, llvmpipe) is given to draw: what its 20 % default shows of
 * the sample at 1000 hairs per tube. In headless Chromium on SwiftShader, 20 % of the sample at 4000 hairs
 * (48,000 lines) took 8–14 s a frame, a frozen tab; display % above the cap shows the cap, and says so.
 */
export const SOFTWARE_STRAND_CAP = 12_000;

/** The context the lines are drawn with, for the GPU display path (gpuStrands.ts). */
export interface GpuContext {
  gl: WebGL2RenderingContext;
  /** Tell the renderer its GL state was changed behind its back (three.js: renderer.resetState()). */
  resetState(): void;
}

/** What showExpanded put on screen. */
export interface ExpandedInfo {
  /** Strands and points expanded (the shown strands). */
  strands: number;
  points: number;
  /** Bytes uploaded (the packed descriptions). */
  bytes: number;
  /** Main-thread milliseconds over its slices: packing, gathering, the upload and expansion call (on the CPU: the expansion). */
  ms: number;
  /** Where the points were computed: the GPU (a vertex shader and transform feedback) or the CPU (expandOnCpu). */
  on: 'gpu' | 'cpu';
  /** The strands put up first (firstFrameSegments): all of them but for a CPU expansion of more than a frame's lines. */
  firstStrands: number;
}

/** A restyle's descriptions as showExpanded keeps them (to expand again when display % shows other strands). */
interface ExpansionSource {
  sets: readonly TubeExpansion[];
  /** Per set its first strand (setStrandStarts). */
  strandStart: Uint32Array;
  /** The sets packed for the shader (null: expanded on the CPU). */
  pack: DisplayPack | null;
}

/**
 * The shown strands of a restyle expanded from its descriptions (showExpanded): lines drawing from the GPU
 * expander's output buffers, or from the points the CPU expansion wrote (a software rasterizer).
 */
interface ExpandedLines {
  /** The buffers the vertices were gathered from (their layout, t and flags). */
  buffers: StrandBuffers;
  times: PreviewTimes;
  vertices: DisplayVertices;
  /** GPU: the output buffers; CPU: null (the points are `cpuPoints`). */
  targets: DisplayTargets | null;
  cpuPoints: { positions: THREE.BufferAttribute; t: THREE.BufferAttribute } | null;
  object: THREE.LineSegments;
  material: THREE.ShaderMaterial;
  source: ExpansionSource;
  /** The per-point colour bytes gathered into the geometry (null: none). */
  colors: Uint8Array | null;
  /** The ranked strands whose points are expanded (the rest are still being expanded: HairView.pending). */
  ready: number;
}

/** How long the rest of a first-frame-first CPU expansion waits, and its slices (HairView.expandPending). */
const PENDING_WAIT_MS = 120;
const PENDING_SLICE_MS = 10;

/** The rest of a CPU expansion put up first strands first (HairView.showExpanded): expanded between frames. */
interface PendingExpansion {
  lines: ExpandedLines;
  steps: Generator<void, number, void>;
  points: { positions: Float32Array; t: Float32Array };
}

/** The shaded mode's preview: ribbons over the shown strands, expanded on the CPU (showExpanded, previewRibbons.ts). */
interface ExpandedRibbons {
  vertices: DisplayVertices;
  ribbons: ShadedStrands;
  /** The per-point colour bytes gathered into the ribbons (null: none). */
  colors: Uint8Array | null;
}

export class HairView {
  readonly group = new THREE.Group();
  private buffers: StrandBuffers | null = null;
  private hashes: Float32Array | null = null;
  private fast: FastStrands | null = null;
  private shaded: ShadedStrands | null = null;
  private viewportHeight = 800;
  private texture: StrandTexture | null = null;
  /** Per-point sRGB bytes for the current buffers (allocated on first use, refilled in place). */
  private pointColors: Uint8Array | null = null;
  /** What pointColors holds: source and texture it was built from (null: stale or never built). */
  private colorsFor: { source: ColorSource; texture: StrandTexture | null } | null = null;
  /** The colour source actually shown and why it differs from the requested one, if it does. */
  private shown: { source: ColorSource; note: string | null } = { source: 'gradient', note: null };
  /** Told when the reason for a colour fallback changes (null: none). */
  onColorNote: ((note: string | null) => void) | null = null;
  /** The most strands drawn whatever display % says (SOFTWARE_STRAND_CAP on a software renderer). */
  strandCap = Infinity;
  /** Told when the cap starts or stops holding display % back, or its numbers change (null: it does not). */
  onCapNote: ((note: string | null) => void) | null = null;
  private capNote: string | null = null;
  /** Bumped by every setBuffers: a slower build of older buffers is dropped. */
  private building = 0;
  /** The index a sliced build made, for the renderer apply() creates next. */
  private prebuilt: FastIndex | undefined = undefined;
  /** The strand hashes and rank order of a tube array (a restyle's buffers share it: both are reused). */
  private ranked: { tube: Uint32Array; hashes: Float32Array; order?: Uint32Array } | null = null;
  /** The GPU display path's context (null: the CPU path only) and its expander, made on first use. */
  private gpu: GpuContext | null = null;
  private expander: GpuDisplayExpander | null = null;
  /** The restyle on screen when it came as descriptions (showExpanded), until the next buffers replace it. */
  private expanded: ExpandedLines | null = null;
  /** The same in the shaded mode: ribbons over the shown strands. */
  private ribbons: ExpandedRibbons | null = null;
  /** The last gathered vertices and what they were gathered for: a restyle of the same layout only retimes them. */
  private gathered: { offsets: Uint32Array; order: Uint32Array; room: number; sets: number; vertices: DisplayVertices } | null = null;
  /**
   * Expand descriptions on the CPU, not in a shader: on a software rasterizer (SwiftShader ran the shader at about
   * 2 µs a vertex, a second for the shown strands of the sample at 4000 hairs; cpuExpand.ts takes tens of ns a point).
   */
  expandOnCpu = false;
  /**
   * The line segments a frame draws on a software rasterizer (Viewport.segmentsPerFrame), or null. A CPU
   * expansion of more strands than that puts up the ones of the first frame first and expands the rest between
   * frames: while a slider is dragged only the first frame of each preview is drawn (the workers' next preview
   * comes before the next frame), and expanding all the shown strands first held each preview back 50–100 ms.
   */
  firstFrameSegments: (() => number) | null = null;
  /** Told when the expanded lines grew past `drawnUpTo` index entries (the rest of a CPU expansion is in). */
  onLinesGrew: ((drawnUpTo: number) => void) | null = null;
  private pending: PendingExpansion | null = null;

  constructor(private display: DisplaySettings) {
    this.group.name = 'hair';
  }

  /** The texture for colour source 'texture' (null: none). */
  setTexture(texture: StrandTexture | null): void {
    this.texture = texture;
    this.colorsFor = null;
    this.apply();
  }

  get hasTexture(): boolean {
    return this.texture !== null;
  }

  /** The colour source on screen (the gradient when the requested one had nothing to show). */
  get shownColorSource(): ColorSource {
    return this.shown.source;
  }

  get current(): StrandBuffers | null {
    return this.buffers;
  }

  /** The fast renderer's lines when they are on screen (the viewport draws them progressively on software). */
  get lines(): THREE.LineSegments | null {
    if (this.expanded?.object.visible) return this.expanded.object;
    return this.fast && this.fast.object.visible ? this.fast.object : null;
  }

  /** Give the view the renderer's context: restyles that come as descriptions are then expanded on the GPU. */
  setGpu(context: GpuContext | null): void {
    this.dropExpanded();
    this.expander?.dispose();
    this.expander = null;
    this.gpu = context;
  }

  /** Whether the hair on screen was expanded on the GPU (showExpanded) rather than drawn from the core's points. */
  get showingExpanded(): boolean {
    return this.expanded !== null || this.ribbons !== null;
  }

  /**
   * Show a restyle of the hair on screen, or new strands of its layout, from their descriptions (one per strand
   * set, in the buffers' strand order): the shown strands (display %) are gathered and expanded — on the GPU into
   * the buffers the lines draw from, or on the CPU (expandOnCpu) — in slices between frames, the hair on screen
   * staying until the new lines are up. `times`: which strands' t the expansion sums again from their points
   * instead of taking the buffers' (PreviewTimes; with 'all' the ribbons take their widths from the descriptions
   * too). Resolves with what was shown, or null, with nothing changed, when it cannot be: another layout than the
   * one on screen (a hairs change), a groom too big for the context's textures, or newer hair or a newer restyle
   * came meanwhile. The next setBuffers replaces it.
   */
  async showExpanded(sets: readonly TubeExpansion[], times: PreviewTimes, sliceMs = 40): Promise<ExpandedInfo | null> {
    const b = this.buffers;
    const hashes = this.hashes;
    const shaded = this.display.mode === 'shaded';
    if (!b || !hashes || (this.display.mode !== 'fast' && !shaded)) return null;
    let at = 0;
    for (const e of sets) {
      if (at + e.strands > b.offsets.length - 1) return null;
      for (let s = at; s < at + e.strands; s++) if (b.offsets[s + 1] - b.offsets[s] !== e.points) return null;
      at += e.strands;
    }
    if (at !== b.offsets.length - 1) return null;
    // Newer than any sliced build or restyle still running: those are dropped.
    const mine = ++this.building;
    this.settlePending();
    // The ribbons read their points as instanced attributes: the shaded mode's preview expands on the CPU.
    const onCpu = shaded || this.expandOnCpu || !this.gpu;
    const order = this.rankOrder(b, hashes);
    const total = order.length;
    const percent = this.shownPercent(b);
    const count = percent >= 100 ? total : prefixCount(hashes, order, percent);
    const old = this.expanded;
    const keep = old !== null && old.buffers === b && old.times === times && (old.targets === null) === onCpu &&
      count <= old.vertices.strands && (old.vertices.strands >= total || count * 4 >= old.vertices.strands);
    // The shown strands only (no room to grow: a preview lasts until its exact hair; a display % beyond it drops it).
    const room = keep && old ? old.vertices.strands : count;
    const sumT = times === 'all' ? () => true : (s: number) => times === 'strays' && (b.flags[s] & STRAND_STRAY) !== 0;
    const firstFrame = this.firstFrameSegments?.() ?? null;
    const g = this.gathered;
    const reuse = g !== null && g.offsets === b.offsets && g.order === order && g.room === room && g.sets === sets.length ? g.vertices : null;
    const work = (function* () {
      const pack = onCpu ? null : yield* packDisplaySetsSteps(sets);
      const strandStart = pack?.strandStart ?? setStrandStarts(sets);
      let vertices: DisplayVertices;
      if (reuse) {
        retimeDisplayVertices(reuse, b.offsets, order, b.t, sumT);  // the same strands: their t and flags only
        vertices = reuse;
      } else {
        vertices = yield* gatherDisplayVerticesSteps(b.offsets, order, room, strandStart, b.t, (s) => isPeriodicStrand(b.flags, s), sumT);
      }
      let points: { positions: Float32Array; t: Float32Array; width?: Float32Array } | null = null;
      let first = vertices.strands;
      let rest: Generator<void, number, void> | null = null;
      if (onCpu) {
        points = { positions: new Float32Array(vertices.t.length * 3), t: new Float32Array(vertices.t.length) };
        // New strands as ribbons: their own widths (the lines draw none).
        if (shaded && times === 'all') points.width = new Float32Array(vertices.t.length);
        // Lines: the first frame's strands first, when the shown ones are more (the ribbons draw every segment).
        if (!shaded && firstFrame !== null) first = Math.min(vertices.strands, Math.max(1, strandsWithin(vertices.ends, 2 * firstFrame)));
        const from = yield* expandVerticesOnCpuSteps(sets, vertices, points.positions, points.t, points.width, 0, first);
        if (first < vertices.strands) rest = expandVerticesOnCpuSteps(sets, vertices, points.positions, points.t, points.width, from);
      }
      return { source: { sets, strandStart, pack } as ExpansionSource, vertices, points, first, rest };
    })();
    const started = performance.now();
    let busy = 0;
    let sliceStart = started;
    let done: {
      source: ExpansionSource; vertices: DisplayVertices; points: { positions: Float32Array; t: Float32Array; width?: Float32Array } | null;
      first: number; rest: Generator<void, number, void> | null;
    };
    for (;;) {
      const step = work.next();
      if (step.done) { done = step.value; break; }
      if (performance.now() - sliceStart >= sliceMs) {
        busy += performance.now() - sliceStart;
        await macrotask();
        if (mine !== this.building || this.buffers !== b) return null;
        sliceStart = performance.now();
      }
    }
    const installStart = performance.now();
    busy += installStart - sliceStart;
    this.gathered = { offsets: b.offsets, order, room, sets: sets.length, vertices: done.vertices };
    if (shaded) {
      let ribbons: ExpandedRibbons;
      try {
        ribbons = this.installRibbons(b, hashes, order, done.vertices, done.points!);
      } catch (error) {
        console.warn('hairtubes: the shaded preview could not be drawn; the exact hair follows', error);
        this.dropRibbons();
        return null;
      }
      this.apply();
      busy += performance.now() - installStart;
      return { strands: ribbons.vertices.strands, points: ribbons.vertices.t.length, bytes: 0, ms: busy, on: 'cpu', firstStrands: ribbons.vertices.strands };
    }
    try {
      this.install(done.source, done.vertices, done.points, times, keep, done.rest === null);
    } catch (error) {
      // A context that cannot run the shader: the exact buffers are on their way, and later restyles expand on the CPU.
      console.warn('hairtubes: GPU display path unavailable; expanding on the CPU', error);
      this.dropExpanded();
      this.gpu?.resetState();
      this.gpu = null;
      return null;
    }
    const e = this.expanded as ExpandedLines | null;
    if (!e) return null;
    e.ready = done.first;
    e.object.geometry.setDrawRange(0, e.vertices.ends[Math.min(count, e.ready)]);
    this.apply();
    busy += performance.now() - installStart;
    if (done.rest && done.points) {
      const pending: PendingExpansion = { lines: e, steps: done.rest, points: done.points };
      this.pending = pending;
      void this.expandPending(pending);
    }
    return {
      strands: e.vertices.strands, points: e.vertices.t.length, bytes: done.source.pack?.bytes ?? 0,
      ms: busy, on: onCpu ? 'cpu' : 'gpu', firstStrands: done.first,
    };
  }

  /**
   * The rest of a CPU expansion, in short slices between frames, after PENDING_WAIT_MS: during a drag the next
   * preview comes first (and drops it: anything that replaces its lines does), so the drag's CPU goes to previews.
   */
  private async expandPending(p: PendingExpansion, sliceMs = PENDING_SLICE_MS): Promise<void> {
    await new Promise((resolve) => setTimeout(resolve, PENDING_WAIT_MS));
    if (this.pending !== p) return;
    for (;;) {
      const start = performance.now();
      let step = p.steps.next();
      while (!step.done && performance.now() - start < sliceMs) step = p.steps.next();
      if (step.done) break;
      await macrotask();
      if (this.pending !== p) return;
    }
    this.pending = null;
    this.completePending(p);
    const e = p.lines;
    if (this.expanded === e) {
      const drawnUpTo = e.object.geometry.drawRange.count;
      this.fitExpanded();
      if (this.expanded === e && e.object.geometry.drawRange.count > drawnUpTo) this.onLinesGrew?.(drawnUpTo);
    }
  }

  /** Every strand of a pending expansion is in: its lines take the points (and the test facility keeps them). */
  private completePending(p: PendingExpansion): void {
    const e = p.lines;
    if (this.expanded !== e || !e.cpuPoints) return;
    const positions = e.cpuPoints.positions.array as Float32Array, t = e.cpuPoints.t.array as Float32Array;
    if (positions !== p.points.positions) positions.set(p.points.positions);
    if (t !== p.points.t) t.set(p.points.t);
    e.cpuPoints.positions.needsUpdate = true;
    e.cpuPoints.t.needsUpdate = true;
    e.ready = e.vertices.strands;
    if (this.keepExpanded) this.kept = { positions: positions.slice(), t: t.slice(), point: e.vertices.point, strands: e.vertices.strands };
  }

  /**
   * Before anything replaces the expanded lines: a pending expansion goes, finished at once for the test facility
   * (keepExpanded: its readback is of every shown strand, however soon the exact hair came).
   */
  private settlePending(): void {
    const p = this.pending;
    if (!p) return;
    this.pending = null;
    if (!this.keepExpanded) return;
    runSteps(p.steps);
    this.completePending(p);
  }

  /** Put expanded strands on screen: new lines for new vertices, else the same lines with new points. */
  private install(source: ExpansionSource, vertices: DisplayVertices, points: { positions: Float32Array; t: Float32Array } | null,
    times: PreviewTimes, keep: boolean, complete: boolean): void {
    const b = this.buffers;
    if (!b) return;
    const gpu = source.pack ? this.gpu : null;
    if (source.pack && !gpu) return;
    if (gpu && source.pack) {
      this.expander ??= new GpuDisplayExpander(gpu.gl);
      if (!this.expander.fits(source.pack)) { gpu.resetState(); return; }
    }
    const expander = gpu ? this.expander : null;
    let e = keep && this.expanded?.vertices === vertices ? this.expanded : null;
    if (!e) {
      const geometry = new THREE.BufferGeometry();
      let targets: DisplayTargets | null = null;
      let cpuPoints: ExpandedLines['cpuPoints'] = null;
      if (gpu && expander) {
        expander.setVertices(vertices);
        targets = expander.createTargets();
        geometry.setAttribute('position', new THREE.GLBufferAttribute(targets.positions, gpu.gl.FLOAT, 3, 4, targets.vertices) as unknown as THREE.BufferAttribute);
        geometry.setAttribute('t', new THREE.GLBufferAttribute(targets.t, gpu.gl.FLOAT, 1, 4, targets.vertices) as unknown as THREE.BufferAttribute);
      } else if (points) {
        cpuPoints = { positions: new THREE.BufferAttribute(points.positions, 3), t: new THREE.BufferAttribute(points.t, 1) };
        geometry.setAttribute('position', cpuPoints.positions);
        geometry.setAttribute('t', cpuPoints.t);
      }
      geometry.setIndex(new THREE.BufferAttribute(vertices.index, 1));
      // Bounds from the hair on screen: a style change moves strands by a fraction of the groom.
      geometry.boundingSphere = this.boundingSphere() ?? new THREE.Sphere();
      const material = this.expanded?.material ?? fastStrandMaterial();
      const object = new THREE.LineSegments(geometry, material);
      object.name = 'strands-expanded';
      object.frustumCulled = false;
      const previous = this.expanded;
      if (previous) {
        this.group.remove(previous.object);
        previous.object.geometry.dispose();
        if (previous.targets) this.expander?.deleteTargets(previous.targets);
        if (previous.material !== material) previous.material.dispose();
      }
      e = { buffers: b, times, vertices, targets, cpuPoints, object, material, source, colors: null, ready: vertices.strands };
      this.expanded = e;
      this.group.add(object);
    } else if (e.targets && expander) {
      expander.setVertices(vertices);  // the same vertices, maybe retimed
    } else if (e.cpuPoints && points) {
      (e.cpuPoints.positions.array as Float32Array).set(points.positions);
      (e.cpuPoints.t.array as Float32Array).set(points.t);
      e.cpuPoints.positions.needsUpdate = true;
      e.cpuPoints.t.needsUpdate = true;
    }
    e.source = source;
    if (e.targets && expander && gpu && source.pack) {
      expander.expand(source.pack, e.targets);
      if (this.keepExpanded) this.kept = { ...expander.readBack(e.targets), point: e.vertices.point, strands: e.vertices.strands };
      gpu.resetState();
    } else if (e.cpuPoints && this.keepExpanded && complete) {
      this.kept = { positions: (e.cpuPoints.positions.array as Float32Array).slice(), t: (e.cpuPoints.t.array as Float32Array).slice(), point: e.vertices.point, strands: e.vertices.strands };
    }
  }

  /** Put a shaded preview on screen: ribbons over the shown strands, in place of the exact ribbons until setBuffers. */
  private installRibbons(b: StrandBuffers, hashes: Float32Array, order: Uint32Array, vertices: DisplayVertices,
    points: { positions: Float32Array; t: Float32Array; width?: Float32Array }): ExpandedRibbons {
    const shown = shownStrandBuffers(b, hashes, order, vertices.strands, points.positions, points.t, points.width);
    const ribbons = createShadedStrands(shown.buffers, shown.hashes);
    ribbons.setViewport(this.viewportHeight);
    ribbons.object.name = 'strands-shaded-preview';
    this.dropRibbons();
    this.ribbons = { vertices, ribbons, colors: null };
    this.group.add(ribbons.object);
    if (this.keepExpanded) this.kept = { positions: points.positions.slice(), t: points.t.slice(), point: vertices.point, strands: vertices.strands };
    return this.ribbons;
  }

  private dropRibbons(): void {
    const r = this.ribbons;
    if (!r) return;
    this.group.remove(r.ribbons.object);
    r.ribbons.dispose();
    this.ribbons = null;
  }

  /** The expanded lines at the display % now: a draw range, or gone when other strands are wanted (the exact hair shows). */
  private fitExpanded(): void {
    const e = this.expanded;
    const b = this.buffers;
    if (this.ribbons && b && this.hashes) {
      // Ribbons hold the shown strands only: another count of them is another set (the exact hair shows meanwhile).
      const percent = this.shownPercent(b);
      const order = this.rankOrder(b, this.hashes);
      const count = percent >= 100 ? order.length : prefixCount(this.hashes, order, percent);
      if (count !== this.ribbons.vertices.strands) this.dropRibbons();
    }
    if (!e || !b || !this.hashes) return;
    const order = this.rankOrder(b, this.hashes);
    const total = order.length;
    const percent = this.shownPercent(b);
    const count = percent >= 100 ? total : prefixCount(this.hashes, order, percent);
    if (count > e.vertices.strands || (e.vertices.strands < total && count * 4 < e.vertices.strands)) {
      this.dropExpanded();  // the restyle's exact hair follows; until then the hair it restyles shows at this %
      return;
    }
    e.object.geometry.setDrawRange(0, e.vertices.ends[Math.min(count, e.ready)]);
  }

  /** The rank order of the buffers' strands (kept with their hashes: a restyle shares it). */
  private rankOrder(b: StrandBuffers, hashes: Float32Array): Uint32Array {
    if (this.ranked?.tube === b.tube && this.ranked.order && this.ranked.order.length === hashes.length) return this.ranked.order;
    const order = rankByHash(hashes);
    if (this.ranked?.tube === b.tube) this.ranked.order = order;
    return order;
  }

  private dropExpanded(): void {
    this.settlePending();
    this.dropRibbons();
    const e = this.expanded;
    if (!e) return;
    this.group.remove(e.object);
    e.object.geometry.dispose();
    e.material.dispose();
    if (e.targets) this.expander?.deleteTargets(e.targets);
    this.expanded = null;
  }

  /**
   * Test facility (window.hairtubes.debug.previewCheck): read every expansion back (a stall the display never
   * makes) and keep the last one, with the buffers' point of each vertex.
   */
  keepExpanded = false;
  kept: { positions: Float32Array; t: Float32Array; point: Uint32Array; strands: number } | null = null;

  setBuffers(buffers: StrandBuffers | null): void {
    this.building++;
    this.swap(buffers, buffers && buffers.offsets.length > 1 ? this.hashesOf(buffers) : null, undefined);
  }

  /** Strand hashes of the buffers' tube array: the ones already made when it is the same array. */
  private hashesOf(buffers: StrandBuffers): Float32Array {
    if (this.ranked?.tube === buffers.tube) return this.ranked.hashes;
    const hashes = strandHashes(buffers.tube);
    this.ranked = { tube: buffers.tube, hashes };
    return hashes;
  }

  /**
   * setBuffers for a big groom (over SLICED_POINTS, lines mode): the rank order and segment index, a pass over
   * every point, are built in slices between frames while the previous hair stays on screen, then swapped in.
   * Resolves when the new hair is up (or a later setBuffers superseded it).
   */
  async setBuffersInSlices(buffers: StrandBuffers, minPoints = SLICED_POINTS, sliceMs = 25): Promise<void> {
    if (this.display.mode !== 'fast' || buffers.positions.length / 3 < minPoints || buffers.offsets.length < 2) {
      this.setBuffers(buffers);
      return;
    }
    const mine = ++this.building;
    const hashes = this.hashesOf(buffers);
    const rankOrder = this.ranked?.tube === buffers.tube ? this.ranked.order : undefined;
    const percent = this.shownPercent(buffers);
    // The box (cached per buffer; none to pass over for a merged groom's, the workers boxed it) and the rank order
    // and index, all in slices.
    const steps = (function* () {
      yield* boxSteps(buffers.positions);
      return yield* fastStrandsIndexSteps(buffers, hashes, percent, rankOrder);
    })();
    let sliceStart = performance.now();
    let built: FastIndex | undefined;
    for (;;) {
      const step = steps.next();
      if (step.done) { built = step.value; break; }
      if (performance.now() - sliceStart >= sliceMs) {
        await macrotask();
        if (mine !== this.building) return;
        sliceStart = performance.now();
      }
    }
    if (mine !== this.building) return;
    if (this.ranked?.tube === buffers.tube) this.ranked.order = built.order;
    this.swap(buffers, hashes, built);
  }

  private swap(buffers: StrandBuffers | null, hashes: Float32Array | null, built: FastIndex | undefined): void {
    this.disposeRenderers();
    this.dropExpanded();
    this.buffers = buffers && buffers.offsets.length > 1 ? buffers : null;
    this.hashes = this.buffers ? hashes : null;
    this.pointColors = null;
    this.colorsFor = null;
    this.prebuilt = built;
    this.apply();
    this.prebuilt = undefined;
  }

  boundingSphere(): THREE.Sphere | null {
    if (!this.buffers || this.buffers.positions.length === 0) return null;
    return boxSphere(this.buffers.positions);
  }

  setViewportHeight(px: number): void {
    this.viewportHeight = px;
    this.shaded?.setViewport(px);
    this.ribbons?.ribbons.setViewport(px);
  }

  /** Display % as drawn: the setting, held to strandCap strands. */
  private shownPercent(buffers: StrandBuffers): number {
    const strands = buffers.offsets.length - 1;
    const percent = this.display.percent;
    if (!(strands * (percent / 100) > this.strandCap)) return percent;
    return (100 * this.strandCap) / strands;
  }

  private updateCapNote(buffers: StrandBuffers, shown: number): void {
    const strands = buffers.offsets.length - 1;
    const note = shown < this.display.percent
      ? `Software rendering: drawing about ${this.strandCap.toLocaleString('en-US')} of ${strands.toLocaleString('en-US')} strands ` +
        `(${shown < 1 ? shown.toFixed(1) : Math.round(shown)} % instead of ${this.display.percent} %); more would take seconds a frame. ` +
        'Exports and the checksum hold every strand.'
      : null;
    if (note !== this.capNote) {
      this.capNote = note;
      this.onCapNote?.(note);
    }
  }

  /** Re-apply display settings (mode, %, colours, width): uniforms and draw ranges only. */
  apply(): void {
    const d = this.display;
    if (!this.buffers || !this.hashes) return;
    const percent = this.shownPercent(this.buffers);
    this.updateCapNote(this.buffers, percent);
    // Only the active renderer is kept: on a big groom each one holds tens of MB of index/attribute data.
    if (d.mode === 'fast' && this.shaded) { this.group.remove(this.shaded.object); this.shaded.dispose(); this.shaded = null; }
    if (d.mode === 'shaded' && this.fast) { this.group.remove(this.fast.object); this.fast.dispose(); this.fast = null; }
    if (d.mode === 'fast' && !this.fast) {
      this.fast = createFastStrands(this.buffers, this.hashes, this.prebuilt, percent);
      this.group.add(this.fast.object);
    }
    if (d.mode === 'shaded' && !this.shaded) {
      this.shaded = createShadedStrands(this.buffers, this.hashes);
      this.shaded.setViewport(this.viewportHeight);
      this.group.add(this.shaded.object);
    }
    if (this.expanded && d.mode !== 'fast') this.dropExpanded();  // the exact buffers are on their way
    if (this.ribbons && d.mode !== 'shaded') this.dropRibbons();
    this.fitExpanded();
    const renderer = this.fast ?? this.shaded;
    const fresh = this.updateColors();
    // A renderer built since the bytes were filled has no attribute yet: hand them over too.
    if (renderer && this.pointColors && this.shown.source !== 'gradient' && (fresh || !renderer.geometry.getAttribute('strandColor'))) {
      renderer.setStrandColors(this.pointColors);
    }
    const shading = colorShading(this.shown.source, d.rootColor, d.tipColor);
    if (this.fast) {
      this.fast.object.visible = d.mode === 'fast' && !this.expanded;
      this.fast.setPercent(percent);
      this.fast.setColors(d.rootColor, d.tipColor, shading);
    }
    if (this.expanded) {
      const now = this.expanded as ExpandedLines | null;
      if (now) {
        applyShading(now.material.uniforms, d.rootColor, d.tipColor, shading);
        const bytes = this.shown.source !== 'gradient' ? this.pointColors : null;
        if (bytes && (now.colors !== bytes || !now.object.geometry.getAttribute('strandColor'))) {
          const gathered = new Uint8Array(now.vertices.point.length * 4);
          now.vertices.point.forEach((p, v) => gathered.set(bytes.subarray(4 * p, 4 * p + 4), 4 * v));
          now.object.geometry.setAttribute('strandColor', new THREE.BufferAttribute(gathered, 4, true));
          now.colors = bytes;
        }
        now.object.visible = true;
      }
    }
    if (this.shaded) {
      this.shaded.object.visible = d.mode === 'shaded' && !this.ribbons;
      this.shaded.setPercent(percent);
      this.shaded.setColors(d.rootColor, d.tipColor, shading);
      this.shaded.setWidth(d.width, d.minPixels);
    }
    const r = this.ribbons;
    if (r) {
      const bytes = this.shown.source !== 'gradient' ? this.pointColors : null;
      if (bytes && r.colors !== bytes) {
        const gathered = new Uint8Array(r.vertices.point.length * 4);
        r.vertices.point.forEach((p, v) => gathered.set(bytes.subarray(4 * p, 4 * p + 4), 4 * v));
        r.ribbons.setStrandColors(gathered);
        r.colors = bytes;
      }
      r.ribbons.object.visible = d.mode === 'shaded';
      r.ribbons.setPercent(100);  // it holds the shown strands only
      r.ribbons.setColors(d.rootColor, d.tipColor, shading);
      r.ribbons.setWidth(d.width, d.minPixels);
    }
  }

  /** Rebuild the per-point colours if the source or texture changed; true when the bytes were (re)filled. */
  private updateColors(): boolean {
    if (!this.buffers) return false;
    const source = this.display.colorSource;
    if (this.colorsFor && this.colorsFor.source === source && this.colorsFor.texture === this.texture) return false;
    this.colorsFor = { source, texture: this.texture };
    const resolved = resolveStrandColors(source, this.buffers, this.texture);
    const previousNote = this.shown.note;
    this.shown = { source: resolved.source, note: resolved.note };
    if (resolved.note !== previousNote) this.onColorNote?.(resolved.note);
    if (!resolved.rgb) return false;
    this.pointColors = pointColorBytes(this.buffers.offsets, resolved.rgb, this.pointColors ?? undefined);
    return true;
  }

  dispose(): void {
    this.disposeRenderers();
    this.dropExpanded();
    this.expander?.dispose();
    this.expander = null;
    this.buffers = null;
    this.pointColors = null;
    this.colorsFor = null;
  }

  private disposeRenderers(): void {
    if (this.fast) { this.group.remove(this.fast.object); this.fast.dispose(); this.fast = null; }
    if (this.shaded) { this.group.remove(this.shaded.object); this.shaded.dispose(); this.shaded = null; }
  }
}
