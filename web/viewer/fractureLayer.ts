// The Voronoi fracture overlay (docs/method.md §10): each cell's outline drawn on the cross-section that defines the
// pattern (debug cellPoints/cellOffsets/cellTube, closed polylines), and optionally every sub-tube's rings
// (subTubeRingPoints/Offsets, one polyline per ring; subTubeInfo: tube, cell, first ring, ring count per
// sub-tube). One colour per (tube, cell) from the stable palette, the same colour "colour by clump" gives that
// cell's strands when clumping is off. Built from the per-tube TubeResult.debug layers like debugLayers.ts:
// geometry is rebuilt per groom, visibility is a flag.
import * as THREE from 'three';
import type { TubeResult } from '../core/groomService';
import { mergePolylines } from './debugLayers';
import { paletteLinear } from './palette';

type TubeDebug = NonNullable<TubeResult['debug']>;
type FractureDebug = Pick<TubeDebug, 'cellPoints' | 'cellOffsets' | 'cellTube' | 'subTubeRingPoints' | 'subTubeRingOffsets' | 'subTubeInfo'>;

/** Lines ready for a LineSegments: points × 3, linear RGB per point, segment index pairs. */
export interface ColoredLines {
  positions: Float32Array;
  colors: Float32Array;
  index: Uint32Array;
}

/** Rings the sub-tube table does not cover (should not happen) are drawn in this grey. */
const UNASSIGNED: [number, number, number] = [0.35, 0.35, 0.35];

function samePoint(points: Float32Array, a: number, b: number): boolean {
  return points[3 * a] === points[3 * b] && points[3 * a + 1] === points[3 * b + 1] && points[3 * a + 2] === points[3 * b + 2];
}

/**
 * Closed polylines as segment pairs: n points give n segments (the last closes the loop), or n − 1 when the
 * polyline already repeats its first point at the end; polylines of fewer than 2 points are skipped.
 */
export function closedSegments(points: Float32Array, offsets: Uint32Array): Uint32Array {
  const pairs: number[] = [];
  for (let i = 0; i + 1 < offsets.length; i++) {
    const a = offsets[i], b = offsets[i + 1];
    if (b - a < 2) continue;
    for (let p = a; p + 1 < b; p++) pairs.push(p, p + 1);
    if (b - a >= 3 && !samePoint(points, a, b - 1)) pairs.push(b - 1, a);
  }
  return Uint32Array.from(pairs);
}

/** Paint polyline `line`'s points [offsets[line], offsets[line+1]) with `rgb`. */
function paint(colors: Float32Array, offsets: Uint32Array, line: number, rgb: readonly number[]): void {
  for (let p = offsets[line]; p < offsets[line + 1]; p++) colors.set(rgb, 3 * p);
}

function assemble(parts: Array<{ points: Float32Array; offsets: Uint32Array; colors: Float32Array }>): ColoredLines {
  const merged = mergePolylines(parts.map((p) => ({ points: p.points, offsets: p.offsets })));
  const colors = new Float32Array(merged.points.length);
  let base = 0;
  for (const p of parts) { colors.set(p.colors.subarray(0, p.points.length), base); base += p.points.length; }
  return { positions: merged.points, colors, index: closedSegments(merged.points, merged.offsets) };
}

/** Offsets rebased to start at 0 (a per-tube layer's offsets normally do; a merged slice may not). */
function local(offsets: Uint32Array): Uint32Array {
  if (offsets.length === 0 || offsets[0] === 0) return offsets;
  const out = new Uint32Array(offsets.length);
  for (let i = 0; i < offsets.length; i++) out[i] = offsets[i] - offsets[0];
  return out;
}

/**
 * The cell outlines of these layers. Cell numbers count each tube's outlines in order (the core writes a tube's
 * cells 0..K−1 in order); the colour is the palette's (tube, cell).
 */
export function cellOutlineLines(layers: FractureDebug[]): ColoredLines {
  const cellsSeen = new Map<number, number>();
  const parts = layers.filter((d) => d.cellOffsets.length > 1).map((d) => {
    const offsets = local(d.cellOffsets);
    const colors = new Float32Array(d.cellPoints.length);
    for (let line = 0; line + 1 < offsets.length; line++) {
      const tube = d.cellTube[line] ?? 0;
      const cell = cellsSeen.get(tube) ?? 0;
      cellsSeen.set(tube, cell + 1);
      paint(colors, offsets, line, paletteLinear(tube, cell));
    }
    return { points: d.cellPoints, offsets, colors };
  });
  return assemble(parts);
}

/** Every sub-tube's rings, coloured by (tube, cell) from subTubeInfo (ring numbers local to each layer). */
export function subTubeRingLines(layers: FractureDebug[]): ColoredLines {
  const parts = layers.filter((d) => d.subTubeRingOffsets.length > 1).map((d) => {
    const offsets = local(d.subTubeRingOffsets);
    const rings = offsets.length - 1;
    const colors = new Float32Array(d.subTubeRingPoints.length);
    for (let ring = 0; ring < rings; ring++) paint(colors, offsets, ring, UNASSIGNED);
    for (let k = 0; k + 3 < d.subTubeInfo.length; k += 4) {
      const [tube, cell, first, count] = [d.subTubeInfo[k], d.subTubeInfo[k + 1], d.subTubeInfo[k + 2], d.subTubeInfo[k + 3]];
      const rgb = paletteLinear(tube, cell);
      for (let ring = first; ring < Math.min(rings, first + count); ring++) paint(colors, offsets, ring, rgb);
    }
    return { points: d.subTubeRingPoints, offsets, colors };
  });
  return assemble(parts);
}

export interface FractureVisibility { fracturePattern: boolean; subTubes: boolean }

export class FractureLayer {
  readonly group = new THREE.Group();
  private pattern: THREE.LineSegments | null = null;
  private rings: THREE.LineSegments | null = null;
  private visibility: FractureVisibility = { fracturePattern: true, subTubes: false };
  // The pattern sits inside the hair: drawn over it (no depth test), like the medial axes.
  private readonly patternMaterial = new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false, transparent: true });
  private readonly ringMaterial = new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.8 });

  constructor() {
    this.group.name = 'fracture';
  }

  /** Layers from the tubes of one groom (tubes without debug, or without fracture, add nothing). */
  setTubes(tubes: TubeResult[]): void {
    const layers = tubes.map((t) => t.debug).filter((d): d is TubeDebug => !!d && !!d.cellOffsets && !!d.subTubeRingOffsets);
    this.pattern = this.replace(this.pattern, cellOutlineLines(layers), this.patternMaterial, 9);
    this.rings = this.replace(this.rings, subTubeRingLines(layers), this.ringMaterial, 8);
    this.apply();
  }

  setVisibility(visibility: FractureVisibility): void {
    this.visibility = { fracturePattern: visibility.fracturePattern, subTubes: visibility.subTubes };
    this.apply();
  }

  /** Whether the last groom had a fracture pattern to show. */
  get hasPattern(): boolean {
    return this.pattern !== null;
  }

  clear(): void {
    this.setTubes([]);
  }

  dispose(): void {
    this.clear();
    this.patternMaterial.dispose();
    this.ringMaterial.dispose();
  }

  private replace(old: THREE.LineSegments | null, lines: ColoredLines, material: THREE.LineBasicMaterial, order: number): THREE.LineSegments | null {
    if (old) { this.group.remove(old); old.geometry.dispose(); }
    if (lines.index.length === 0) return null;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(lines.positions, 3));
    g.setAttribute('color', new THREE.BufferAttribute(lines.colors, 3));
    g.setIndex(new THREE.BufferAttribute(lines.index, 1));
    g.computeBoundingSphere();
    const object = new THREE.LineSegments(g, material);
    object.renderOrder = order;
    this.group.add(object);
    return object;
  }

  private apply(): void {
    if (this.pattern) this.pattern.visible = this.visibility.fracturePattern;
    if (this.rings) this.rings.visible = this.visibility.subTubes;
  }
}
