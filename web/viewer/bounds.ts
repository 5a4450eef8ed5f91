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

function bounds(positions: Float32Array): Bounds {
  let b = cache.get(positions);
  if (b) return b;
  let minX = Infinity, minY = Infinity, minZ = Infinity, maxX = -Infinity, maxY = -Infinity, maxZ = -Infinity;
  for (let i = 0; i + 2 < positions.length; i += 3) {
    const x = positions[i], y = positions[i + 1], z = positions[i + 2];
    if (x < minX) minX = x;
    if (x > maxX) maxX = x;
    if (y < minY) minY = y;
    if (y > maxY) maxY = y;
    if (z < minZ) minZ = z;
    if (z > maxZ) maxZ = z;
  }
  b = { box: minX > maxX ? null : new THREE.Box3(new THREE.Vector3(minX, minY, minZ), new THREE.Vector3(maxX, maxY, maxZ)) };
  cache.set(positions, b);
  return b;
}

/** The sphere around the points' box (null for none). */
export function boxSphere(positions: Float32Array): THREE.Sphere | null {
  const { box } = bounds(positions);
  return box ? box.getBoundingSphere(new THREE.Sphere()) : null;
}

/** three.js's BufferGeometry.computeBoundingSphere over these positions: the box's centre, the farthest point. */
export function geometrySphere(positions: Float32Array): THREE.Sphere | null {
  const b = bounds(positions);
  if (b.geometry === undefined) {
    if (!b.box) {
      b.geometry = null;
    } else {
      const c = b.box.getCenter(new THREE.Vector3());
      let max = 0;
      for (let i = 0; i + 2 < positions.length; i += 3) {
        const dx = positions[i] - c.x, dy = positions[i + 1] - c.y, dz = positions[i + 2] - c.z;
        const d = dx * dx + dy * dy + dz * dz;
        if (d > max) max = d;
      }
      b.geometry = new THREE.Sphere(c, Math.sqrt(max));
    }
  }
  return b.geometry ? b.geometry.clone() : null;
}

/** Give a geometry over these positions its bounding sphere (computeBoundingSphere's, without its passes). */
export function setBoundingSphere(geometry: THREE.BufferGeometry, positions: Float32Array): void {
  geometry.boundingSphere = geometrySphere(positions) ?? new THREE.Sphere(new THREE.Vector3(), 0);
}
