// Bounding spheres of big position buffers from typed-array loops, once per buffer (cached). three.js's
// computeBoundingSphere goes through a Vector3 per point, and the hair, its roots and its tips each asked for one:
// over a second of main thread for 6.4 M points (issue 12). Same spheres as before: geometrySphere is three's
// (the box's centre, the farthest point's distance), boxSphere the box's own (what the hair was framed with).
import * as THREE from 'three';

interface Bounds {
  box: THREE.Box3 | null;
  geometry?: THREE.Sphere | null;
}

const cache = new WeakMap<Float32Array, Bounds>();

/** Points per step of sphereSteps (a few ms). */
const BOUNDS_STEP = 1 << 19;

function bounds(positions: Float32Array): Bounds {
  const steps = boundsSteps(positions, Infinity);
  for (;;) {
    const step = steps.next();
    if (step.done) return step.value;
  }
}

/** The box pass as steps (a yield every `step` points); the result is cached per buffer. */
function* boundsSteps(positions: Float32Array, step = BOUNDS_STEP): Generator<void, Bounds, void> {
  let b = cache.get(positions);
  if (b) return b;
  let minX = Infinity, minY = Infinity, minZ = Infinity, maxX = -Infinity, maxY = -Infinity, maxZ = -Infinity;
  const n = Math.floor(positions.length / 3);
  for (let from = 0; from < n; from += step) {
    const to = Math.min(n, from + step);
    for (let i = 3 * from; i < 3 * to; i += 3) {
      const x = positions[i], y = positions[i + 1], z = positions[i + 2];
      if (x < minX) minX = x;
      if (x > maxX) maxX = x;
      if (y < minY) minY = y;
      if (y > maxY) maxY = y;
      if (z < minZ) minZ = z;
      if (z > maxZ) maxZ = z;
    }
    if (to < n) yield;
  }
  b = { box: minX > maxX ? null : new THREE.Box3(new THREE.Vector3(minX, minY, minZ), new THREE.Vector3(maxX, maxY, maxZ)) };
  cache.set(positions, b);
  return b;
}

/** The farthest point's distance from the box centre, squared, as steps. */
function* farthestSteps(positions: Float32Array, c: THREE.Vector3, step: number): Generator<void, number, void> {
  let max = 0;
  const n = Math.floor(positions.length / 3);
  for (let from = 0; from < n; from += step) {
    const to = Math.min(n, from + step);
    for (let i = 3 * from; i < 3 * to; i += 3) {
      const dx = positions[i] - c.x, dy = positions[i + 1] - c.y, dz = positions[i + 2] - c.z;
      const d = dx * dx + dy * dy + dz * dz;
      if (d > max) max = d;
    }
    if (to < n) yield;
  }
  return max;
}

/**
 * Both passes behind geometrySphere and boxSphere as steps, for a big buffer built between frames (the hair of a
 * 1,000-tube groom is 6.4 M points: 210 ms in one task). Afterwards both answer from the cache.
 */
export function* sphereSteps(positions: Float32Array, step = BOUNDS_STEP): Generator<void, void, void> {
  const b = yield* boundsSteps(positions, step);
  if (b.geometry !== undefined) return;
  if (!b.box) { b.geometry = null; return; }
  const c = b.box.getCenter(new THREE.Vector3());
  b.geometry = new THREE.Sphere(c, Math.sqrt(yield* farthestSteps(positions, c, step)));
}

/** The sphere around the points' box (null for none). */
export function boxSphere(positions: Float32Array): THREE.Sphere | null {
  const { box } = bounds(positions);
  return box ? box.getBoundingSphere(new THREE.Sphere()) : null;
}

/** three.js's BufferGeometry.computeBoundingSphere over these positions: the box's centre, the farthest point. */
export function geometrySphere(positions: Float32Array): THREE.Sphere | null {
  const steps = sphereSteps(positions, Infinity);
  while (!steps.next().done) { /* one task */ }
  const b = bounds(positions);
  return b.geometry ? b.geometry.clone() : null;
}

/** Give a geometry over these positions its bounding sphere (computeBoundingSphere's, without its passes). */
export function setBoundingSphere(geometry: THREE.BufferGeometry, positions: Float32Array): void {
  geometry.boundingSphere = geometrySphere(positions) ?? new THREE.Sphere(new THREE.Vector3(), 0);
}
