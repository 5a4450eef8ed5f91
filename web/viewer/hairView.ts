// The hair on screen: one groom's merged strand buffers, drawn by the fast (lines) or shaded (ribbons) renderer.
// A new groom replaces the old one only when its buffers arrive, so the previous hair stays visible meanwhile.
// Only the active mode's renderer exists (built on switch); both use the same per-strand hashes.
import * as THREE from 'three';
import type { StrandBuffers } from '../core/session';
import type { DisplaySettings } from '../app/state';
import { strandHashes } from './displaySubset';
import { createFastStrands, type FastStrands } from './strandsFast';
import { createShadedStrands, type ShadedStrands } from './strandsShaded';

export class HairView {
  readonly group = new THREE.Group();
  private buffers: StrandBuffers | null = null;
  private hashes: Float32Array | null = null;
  private fast: FastStrands | null = null;
  private shaded: ShadedStrands | null = null;
  private viewportHeight = 800;

  constructor(private display: DisplaySettings) {
    this.group.name = 'hair';
  }

  get current(): StrandBuffers | null {
    return this.buffers;
  }

  setBuffers(buffers: StrandBuffers | null): void {
    this.disposeRenderers();
    this.buffers = buffers && buffers.offsets.length > 1 ? buffers : null;
    this.hashes = this.buffers ? strandHashes(this.buffers.tube) : null;
    this.apply();
  }

  boundingSphere(): THREE.Sphere | null {
    if (!this.buffers || this.buffers.positions.length === 0) return null;
    const box = new THREE.Box3();
    const p = this.buffers.positions;
    const v = new THREE.Vector3();
    for (let i = 0; i < p.length; i += 3) box.expandByPoint(v.set(p[i], p[i + 1], p[i + 2]));
    return box.getBoundingSphere(new THREE.Sphere());
  }

  setViewportHeight(px: number): void {
    this.viewportHeight = px;
    this.shaded?.setViewport(px);
  }

  /** Re-apply display settings (mode, %, colours, width): uniforms and draw ranges only. */
  apply(): void {
    const d = this.display;
    if (!this.buffers || !this.hashes) return;
    // Only the active renderer is kept: on a big groom each one holds tens of MB of index/attribute data.
    if (d.mode === 'fast' && this.shaded) { this.group.remove(this.shaded.object); this.shaded.dispose(); this.shaded = null; }
    if (d.mode === 'shaded' && this.fast) { this.group.remove(this.fast.object); this.fast.dispose(); this.fast = null; }
    if (d.mode === 'fast' && !this.fast) {
      this.fast = createFastStrands(this.buffers, this.hashes);
      this.group.add(this.fast.object);
    }
    if (d.mode === 'shaded' && !this.shaded) {
      this.shaded = createShadedStrands(this.buffers, this.hashes);
      this.shaded.setViewport(this.viewportHeight);
      this.group.add(this.shaded.object);
    }
    if (this.fast) {
      this.fast.object.visible = d.mode === 'fast';
      this.fast.setPercent(d.percent);
      this.fast.setColors(d.rootColor, d.tipColor);
    }
    if (this.shaded) {
      this.shaded.object.visible = d.mode === 'shaded';
      this.shaded.setPercent(d.percent);
      this.shaded.setColors(d.rootColor, d.tipColor);
      this.shaded.setWidth(d.width, d.minPixels);
    }
  }

  dispose(): void {
    this.disposeRenderers();
    this.buffers = null;
  }

  private disposeRenderers(): void {
    if (this.fast) { this.group.remove(this.fast.object); this.fast.dispose(); this.fast = null; }
    if (this.shaded) { this.group.remove(this.shaded.object); this.shaded.dispose(); this.shaded = null; }
  }
}
