// Bounding spheres of big position buffers from typed-array loops, once per buffer (cached). three.js's
// computeBoundingSphere goes through a Vector3 per point, and the hair, its roots and its tips each asked for one:
// over a second of main thread for 6.4 M points (issue 12). geometrySphere is three's (the box's centre, the farthest
// point's distance: the mesh's); boxSphere the box's own, what the hair is framed and culled by, which needs no pass
// at all for a merged groom (the workers box their tubes, core/positionsBox.ts).
import * as THREE from 'three';
import { emptyBox, farthestSquared, growBox, knownBox } from '../core/positionsBox';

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

/**
 * The box pass as steps (a yield every `step` points); the result is cached per buffer. A box the workers made for
 * these positions (core/positionsBox.ts: a merged groom's) stands in for the pass: the same box, no pass.
 */
function* boundsSteps(positions: Float32Array, step = BOUNDS_STEP): Generator<void, Bounds, void> {
  let b = cache.get(positions);
  if (b) return b;
  let box = knownBox(positions);
  if (!box) {
    const grown = emptyBox();
    const n = Math.floor(positions.length / 3);
    for (let from = 0; from < n; from += step) {
      const to = Math.min(n, from + step);
      growBox(grown, positions, from, to);
      if (to < n) yield;
    }
    box = grown;
  }
  const [minX, minY, minZ, maxX, maxY, maxZ] = box;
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
    max = farthestSquared(positions, c.x, c.y, c.z, from, to, max);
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

/** The box pass alone as steps (boxSphere then answers from the cache); no steps for a box the workers made. */
export function* boxSteps(positions: Float32Array, step = BOUNDS_STEP): Generator<void, void, void> {
  yield* boundsSteps(positions, step);
}

/**
 * Give a geometry over (a part of) these positions the sphere around their box: a bound of every point, a little
 * looser than three's (the box centre's farthest point), and it needs no pass over the points when the workers made
 * the box. The hair's geometries use it; three's own sphere (setBoundingSphere) stays for the mesh.
 */
export function setBoxSphere(geometry: THREE.BufferGeometry, positions: Float32Array): void {
  geometry.boundingSphere = boxSphere(positions) ?? new THREE.Sphere(new THREE.Vector3(), 0);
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
