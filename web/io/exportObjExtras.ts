// More Wavefront OBJ: guide curves (e.g. the medial axes, DebugLayers.medialPoints / medialOffsets) as polylines,
// and the fracture sub-tubes as closed surfaces built from their rings. 1-based indices that count across objects,
// float32 values written shortest round-trip (as exportObj does), chunked output (see chunks.ts).
import { ChunkBuilder } from './chunks';
import type { GroomFrame } from '../core/frame';
import { vertexLine } from './exportObj';
import { groupCurvesById } from './strandData';

/** The rings of the fracture sub-tubes, as the core hands them out. */
export interface SubTubeRings {
  /** Every ring's points, flattened × 3. */
  ringPoints: Float32Array;
  /** Point offset of each ring (rings + 1). */
  ringOffsets: Uint32Array;
  /** 4 per sub-tube: tube id, cell, first ring, ring count (the rings run root → tip). */
  info: Uint32Array;
}

function checkPolylines(what: string, points: Float32Array, offsets: Uint32Array): void {
  const count = offsets.length - 1;
  if (count < 0 || points.length % 3 !== 0 || offsets[0] !== 0 || offsets[count] !== points.length / 3) {
    throw new RangeError(`${what}: offsets must run from 0 to the point count (points × 3 values)`);
  }
  for (let k = 0; k < count; k++) if (offsets[k + 1] < offsets[k]) throw new RangeError(`${what}: offsets decrease at ${k}`);
}

// --- guides ------------------------------------------------------------------------------------------------------------

/**
 * Polylines as OBJ: one `o guides_<id>` per id (ids[k] of polyline k, default k), its vertices, one `l` per
 * polyline. Polylines under two points are left out (an `l` needs two).
 */
export function generateGuidesObjChunks(
  points: Float32Array, offsets: Uint32Array, ids?: ArrayLike<number>, frame?: GroomFrame,
): Generator<string> {
  checkPolylines('guides', points, offsets);
  if (ids && ids.length !== offsets.length - 1) throw new RangeError(`guides: ${ids.length} ids for ${offsets.length - 1} polylines`);
  return guidesChunks(points, offsets, ids, frame);
}

function* guidesChunks(points: Float32Array, offsets: Uint32Array, ids?: ArrayLike<number>, frame?: GroomFrame): Generator<string> {
  const groups = groupCurvesById(offsets, ids);
  const b = new ChunkBuilder();
  b.push(`# hairtubes guides: ${groups.length} objects, ${points.length / 3} points\n# one \`l\` polyline per guide, root first\n`);
  let base = 1;
  for (const group of groups) {
    b.push(`o guides_${group.id}\n`);
    for (const k of group.curves) {
      for (let p = offsets[k]; p < offsets[k + 1]; p++) if (b.push(vertexLine(points, p, frame))) yield b.take();
    }
    for (const k of group.curves) {
      b.push('l');
      for (let i = 0; i < offsets[k + 1] - offsets[k]; i++) if (b.push(` ${base + i}`)) yield b.take();
      b.push('\n');
      base += offsets[k + 1] - offsets[k];
    }
  }
  yield b.take();
}

/** The guides OBJ as chunks (concatenate them in order). */
export function exportGuidesObjChunks(points: Float32Array, offsets: Uint32Array, ids?: ArrayLike<number>): string[] {
  return Array.from(generateGuidesObjChunks(points, offsets, ids));
}

export function exportGuidesObj(points: Float32Array, offsets: Uint32Array, ids?: ArrayLike<number>): string {
  return exportGuidesObjChunks(points, offsets, ids).join('');
}

// --- sub-tubes ---------------------------------------------------------------------------------------------------------

function checkSubTubes({ ringPoints, ringOffsets, info }: SubTubeRings): void {
  checkPolylines('sub-tubes', ringPoints, ringOffsets);
  if (info.length % 4 !== 0) throw new RangeError('sub-tubes: info must hold 4 values per sub-tube');
  const rings = ringOffsets.length - 1;
  for (let j = 0; j < info.length; j += 4) {
    const first = info[j + 2], count = info[j + 3];
    if (first + count > rings) throw new RangeError(`sub-tubes: sub-tube ${j / 4} uses rings ${first}…${first + count - 1} of ${rings}`);
    for (let k = first + 1; k < first + count; k++) {
      if (ringOffsets[k + 1] - ringOffsets[k] !== ringOffsets[first + 1] - ringOffsets[first]) {
        throw new RangeError(`sub-tubes: the rings of sub-tube ${j / 4} differ in point count`);
      }
    }
  }
}

/**
 * The polygon on `corners` (vertices; `pointOf` gives each one's ring point) with repeated consecutive vertices and
 * positions dropped; null when fewer than three remain or the area is zero (collinear) — an importer would keep
 * such a face and shade it badly.
 */
function cleanFace(points: Float32Array, corners: number[], pointOf: (v: number) => number): number[] | null {
  const same = (u: number, v: number) => {
    if (u === v) return true;
    const a = 3 * pointOf(u), b = 3 * pointOf(v);
    return points[a] === points[b] && points[a + 1] === points[b + 1] && points[a + 2] === points[b + 2];
  };
  const kept: number[] = [];
  for (const c of corners) if (kept.length === 0 || !same(kept[kept.length - 1], c)) kept.push(c);
  while (kept.length > 1 && same(kept[kept.length - 1], kept[0])) kept.pop();
  if (kept.length < 3) return null;
  // Newell's vector area against the square of the longest edge: a relative test, so tiny faces near a taper tip stay.
  let nx = 0, ny = 0, nz = 0, longest = 0;
  for (let i = 0; i < kept.length; i++) {
    const a = 3 * pointOf(kept[i]), b = 3 * pointOf(kept[(i + 1) % kept.length]);
    const ax = points[a], ay = points[a + 1], az = points[a + 2];
    const bx = points[b], by = points[b + 1], bz = points[b + 2];
    nx += (ay - by) * (az + bz);
    ny += (az - bz) * (ax + bx);
    nz += (ax - bx) * (ay + by);
    longest = Math.max(longest, (bx - ax) ** 2 + (by - ay) ** 2 + (bz - az) ** 2);
  }
  const area2 = nx * nx + ny * ny + nz * nz;
  return area2 > 1e-24 * longest * longest ? kept : null;
}

/**
 * Sub-tube surfaces as OBJ: one `o tube_<id>_cell_<c>` per sub-tube with rings; quads between consecutive rings
 * (around each ring, wrapping) and an n-gon cap on each end ring (the root cap reversed, so every face winds the
 * same way around the closed surface). Equal points of a ring are welded into one vertex: a ring collapsed to a
 * point (a sub-tube tapered to its tip) becomes a single vertex that the side quads fan into as triangles, and
 * gets no cap. Faces left with under three distinct corners or zero area are dropped, never written.
 */
export function generateSubTubesObjChunks(subTubes: SubTubeRings, frame?: GroomFrame): Generator<string> {
  checkSubTubes(subTubes);
  return subTubesChunks(subTubes, frame);
}

function* subTubesChunks({ ringPoints, ringOffsets, info }: SubTubeRings, frame?: GroomFrame): Generator<string> {
  const b = new ChunkBuilder();
  b.push(`# hairtubes fracture sub-tubes: ${info.length / 4} sub-tubes\n# one object per sub-tube: quads between rings, capped ends\n`);
  let base = 1; // OBJ index of the sub-tube's first vertex
  for (let j = 0; j < info.length; j += 4) {
    const [tube, cell, first, count] = [info[j], info[j + 1], info[j + 2], info[j + 3]];
    if (count === 0) continue;
    const n = ringOffsets[first + 1] - ringOffsets[first];
    if (n === 0) continue;
    b.push(`o tube_${tube}_cell_${cell}\n`);

    // vertexOf[r][i]: the sub-tube vertex of point i of ring r (the first ring point at that position);
    // pointOf[v]: the ring point written as vertex v.
    const pointOf: number[] = [];
    const vertexOf: number[][] = [];
    for (let r = 0; r < count; r++) {
      const start = ringOffsets[first + r];
      const seen = new Map<string, number>();
      const ring: number[] = [];
      for (let i = 0; i < n; i++) {
        const p = start + i;
        const key = `${ringPoints[3 * p]},${ringPoints[3 * p + 1]},${ringPoints[3 * p + 2]}`;
        let v = seen.get(key);
        if (v === undefined) {
          v = pointOf.length;
          seen.set(key, v);
          pointOf.push(p);
          if (b.push(vertexLine(ringPoints, p, frame))) yield b.take();
        }
        ring.push(v);
      }
      vertexOf.push(ring);
    }
    const face = (corners: number[]) => {
      const kept = cleanFace(ringPoints, corners, (v) => pointOf[v]);
      if (!kept) return false;
      b.push('f');
      for (const v of kept) b.push(` ${base + v}`);
      return b.push('\n');
    };

    // Sides: n quads around each pair of rings (one for n = 2: the second would be the first seen from behind).
    const around = n === 2 ? 1 : n;
    for (let r = 0; r + 1 < count; r++) {
      const [lo, hi] = [vertexOf[r], vertexOf[r + 1]];
      for (let i = 0; i < around; i++) {
        const k = (i + 1) % n;
        if (face([lo[i], lo[k], hi[k], hi[i]])) yield b.take();
      }
    }
    // Caps (one face for a single ring).
    if (count > 1 && face([...vertexOf[0]].reverse())) yield b.take();
    if (face(vertexOf[count - 1])) yield b.take();
    base += pointOf.length;
  }
  yield b.take();
}

/** The sub-tube OBJ as chunks (concatenate them in order). */
export function exportSubTubesObjChunks(subTubes: SubTubeRings): string[] {
  return Array.from(generateSubTubesObjChunks(subTubes));
}

export function exportSubTubesObj(subTubes: SubTubeRings): string {
  return exportSubTubesObjChunks(subTubes).join('');
}
