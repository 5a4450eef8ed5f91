// The hair on screen: one groom's merged strand buffers, drawn by the fast (lines) or shaded (ribbons) renderer.
// A new groom replaces the old one only when its buffers arrive, so the previous hair stays visible meanwhile.
// Only the active mode's renderer exists (built on switch); both use the same per-strand hashes and the same
// per-point colour bytes (strandColors.ts), which are rebuilt only when the buffers, the colour source or the
// texture change — never for a root/tip colour drag (uniforms).
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import type { ColorSource, DisplaySettings } from './displayTypes';
import { boxSphere, sphereSteps } from './bounds';
import { strandHashes } from './displaySubset';
import { colorShading, pointColorBytes, resolveStrandColors, type StrandTexture } from './strandColors';
import { macrotask } from '../core/macrotask';
import { createFastStrands, fastStrandsIndexSteps, type FastIndex, type FastStrands } from './strandsFast';
import { createShadedStrands, type ShadedStrands } from './strandsShaded';

/** Points from which setBuffersInSlices builds between frames (the sample groom at 1000 hairs is 1.9 M). */
export const SLICED_POINTS = 4_000_000;

/**
 * The most strands a software rasterizer (SwiftShader, llvmpipe) is given to draw: what its 20 % default shows of
 * the sample at 1000 hairs per tube. In headless Chromium on SwiftShader, 20 % of the sample at 4000 hairs
 * (48,000 lines) took 8–14 s a frame, a frozen tab; display % above the cap shows the cap, and says so.
 */
export const SOFTWARE_STRAND_CAP = 12_000;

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
    return this.fast && this.fast.object.visible ? this.fast.object : null;
  }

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
    // The bounding sphere (cached per buffer) and the rank order and index, all in slices.
    const steps = (function* () {
      yield* sphereSteps(buffers.positions);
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
    const renderer = this.fast ?? this.shaded;
    const fresh = this.updateColors();
    // A renderer built since the bytes were filled has no attribute yet: hand them over too.
    if (renderer && this.pointColors && this.shown.source !== 'gradient' && (fresh || !renderer.geometry.getAttribute('strandColor'))) {
      renderer.setStrandColors(this.pointColors);
    }
    const shading = colorShading(this.shown.source, d.rootColor, d.tipColor);
    if (this.fast) {
      this.fast.object.visible = d.mode === 'fast';
      this.fast.setPercent(percent);
      this.fast.setColors(d.rootColor, d.tipColor, shading);
    }
    if (this.shaded) {
      this.shaded.object.visible = d.mode === 'shaded';
      this.shaded.setPercent(percent);
      this.shaded.setColors(d.rootColor, d.tipColor, shading);
      this.shaded.setWidth(d.width, d.minPixels);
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
    this.buffers = null;
    this.pointColors = null;
    this.colorsFor = null;
  }

  private disposeRenderers(): void {
    if (this.fast) { this.group.remove(this.fast.object); this.fast.dispose(); this.fast = null; }
    if (this.shaded) { this.group.remove(this.shaded.object); this.shaded.dispose(); this.shaded = null; }
  }
}
