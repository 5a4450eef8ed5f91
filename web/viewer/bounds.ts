// One bounding sphere per positions buffer, from one pass over the floats: the sphere around their box, which
// holds every point. three.js's computeBoundingSphere makes two passes through Vector3 objects, and the hair,
// its roots and its tips each asked for one: over a second of main thread for 6.4 M points (issue 12).
import * as THREE from 'three';

const cache = new WeakMap<Float32Array, THREE.Sphere>();

/** The sphere around the box of these xyz points (non-finite ones skipped); null when there is none. */
export function pointsBoundingSphere(positions: Float32Array): THREE.Sphere | null {
  const cached = cache.get(positions);
  if (cached) return cached.clone();
  let minX = Infinity, minY = Infinity, minZ = Infinity, maxX = -Infinity, maxY = -Infinity, maxZ = -Infinity;
  for (let i = 0; i + 2 < positions.length; i += 3) {
    const x = positions[i], y = positions[i + 1], z = positions[i + 2];
    if (!(x - x === 0 && y - y === 0 && z - z === 0)) continue; // NaN or ±Infinity
    if (x < minX) minX = x;
    if (x > maxX) maxX = x;
    if (y < minY) minY = y;
    if (y > maxY) maxY = y;
    if (z < minZ) minZ = z;
    if (z > maxZ) maxZ = z;
  }
  if (minX > maxX) return null;
  const box = new THREE.Box3(new THREE.Vector3(minX, minY, minZ), new THREE.Vector3(maxX, maxY, maxZ));
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  cache.set(positions, sphere);
  return sphere.clone();
}

/** Give a geometry over these positions its bounding sphere without three.js's two passes. */
export function setBoundingSphere(geometry: THREE.BufferGeometry, positions: Float32Array): void {
  geometry.boundingSphere = pointsBoundingSphere(positions) ?? new THREE.Sphere();
}
