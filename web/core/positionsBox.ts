// The box of a positions buffer (the least and greatest x, y and z), made where the points are made. Each worker boxes
// its tube's positions as it copies them out (handler.ts), the merge joins the tubes' boxes and remembers the joined
// box for the merged positions (merge.ts), and the viewer's bounds (viewer/bounds.ts) take it from here instead of
// passing over every point on the main thread: that pass was 120 ms of main thread a restyle for the sample at 4000
// hairs per tube (issue 13: bounding volumes come from the tubes, not from the points).
// NaN coordinates are skipped, as the viewer's own pass skips them, so the box is the one that pass would find.

/** [minX, minY, minZ, maxX, maxY, maxZ]; a box of no points is +∞ … −∞. */
export type PositionsBox = [number, number, number, number, number, number];

export function emptyBox(): PositionsBox {
  return [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
}

/** The box of the points x, y, z of `positions` (a NaN coordinate is left out of its axis). */
export function boxOf(positions: Float32Array): PositionsBox {
  return growBox(emptyBox(), positions, 0, Math.floor(positions.length / 3));
}

/** Grow `box` by points from … to − 1 of `positions` (in place; returned): the one box loop, sliced or not. */
export function growBox(box: PositionsBox, positions: Float32Array, from: number, to: number): PositionsBox {
  let [minX, minY, minZ, maxX, maxY, maxZ] = box;
  for (let i = 3 * from; i < 3 * to; i += 3) {
    const x = positions[i], y = positions[i + 1], z = positions[i + 2];
    if (x < minX) minX = x;
    if (x > maxX) maxX = x;
    if (y < minY) minY = y;
    if (y > maxY) maxY = y;
    if (z < minZ) minZ = z;
    if (z > maxZ) maxZ = z;
  }
  box[0] = minX; box[1] = minY; box[2] = minZ; box[3] = maxX; box[4] = maxY; box[5] = maxZ;
  return box;
}

/** The greatest squared distance from (cx, cy, cz) of points from … to − 1, at least `max` (NaN distances left out). */
export function farthestSquared(positions: Float32Array, cx: number, cy: number, cz: number, from: number, to: number, max: number): number {
  for (let i = 3 * from; i < 3 * to; i += 3) {
    const dx = positions[i] - cx, dy = positions[i + 1] - cy, dz = positions[i + 2] - cz;
    const d = dx * dx + dy * dy + dz * dz;
    if (d > max) max = d;
  }
  return max;
}

/** The box of the union of the boxes' points: exactly the box of the concatenated positions. */
export function joinBoxes(boxes: Iterable<Readonly<PositionsBox>>): PositionsBox {
  const out = emptyBox();
  for (const b of boxes) {
    for (let k = 0; k < 3; k++) {
      if (b[k] < out[k]) out[k] = b[k];
      if (b[k + 3] > out[k + 3]) out[k + 3] = b[k + 3];
    }
  }
  return out;
}

/** A well-formed box off the wire: six numbers, none NaN (±∞ only for an empty axis). */
export function isPositionsBox(value: unknown): value is PositionsBox {
  return Array.isArray(value) && value.length === 6 && value.every((v) => typeof v === 'number' && !Number.isNaN(v));
}

const known = new WeakMap<Float32Array, PositionsBox>();

/** Remember the box of these positions (the caller vouches for it: the join of its parts' boxes). */
export function rememberBox(positions: Float32Array, box: PositionsBox): void {
  known.set(positions, box);
}

/** The remembered box of these positions, if any. */
export function knownBox(positions: Float32Array): Readonly<PositionsBox> | undefined {
  return known.get(positions);
}

/**
 * three.js's bounding sphere of these points (BufferGeometry.computeBoundingSphere: the box's centre, the farthest
 * point's distance from it), as [cx, cy, cz, radius]; null for no box. The same arithmetic as the viewer's own
 * passes (viewer/bounds.ts geometrySphere, which run these loops in slices), so the worker can make the mesh's sphere (a 690 k-vertex mesh: 40 ms
 * of main thread) and the page take it as it is.
 */
export function sphereOf(positions: Float32Array): [number, number, number, number] | null {
  const [minX, minY, minZ, maxX, maxY, maxZ] = boxOf(positions);
  if (minX > maxX) return null;
  // THREE.Box3.getCenter: (min + max) · 0.5.
  const cx = (minX + maxX) * 0.5, cy = (minY + maxY) * 0.5, cz = (minZ + maxZ) * 0.5;
  return [cx, cy, cz, Math.sqrt(farthestSquared(positions, cx, cy, cz, 0, Math.floor(positions.length / 3), 0))];
}

/** A well-formed sphere off the wire: four finite numbers, the radius ≥ 0. */
export function isSphere(value: unknown): value is [number, number, number, number] {
  return Array.isArray(value) && value.length === 4 && value.every((v) => typeof v === 'number' && Number.isFinite(v)) && value[3] >= 0;
}
