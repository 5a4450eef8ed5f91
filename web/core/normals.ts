// Vertex normals of the cleaned mesh for display, made in the worker next to the mesh layers (handler.ts) so the
// main thread does not spend half a second on a 1 M-face mesh (issue 12). The same operations in the same order
// as three.js's BufferGeometry.computeVertexNormals on an indexed geometry (area-weighted face normals summed in a
// Float32Array, then each scaled by 1 / length), so the bytes are the same as three.js would make.
export function vertexNormals(positions: Float32Array, triangles: Uint32Array): Float32Array {
  const n = new Float32Array(positions.length);
  const p = positions;
  for (let i = 0; i + 2 < triangles.length; i += 3) {
    const a = 3 * triangles[i], b = 3 * triangles[i + 1], c = 3 * triangles[i + 2];
    // cb = pC − pB, ab = pA − pB, cb × ab
    const cbx = p[c] - p[b], cby = p[c + 1] - p[b + 1], cbz = p[c + 2] - p[b + 2];
    const abx = p[a] - p[b], aby = p[a + 1] - p[b + 1], abz = p[a + 2] - p[b + 2];
    const x = cby * abz - cbz * aby, y = cbz * abx - cbx * abz, z = cbx * aby - cby * abx;
    // All three read before any is written, as three.js does (a triangle with a repeated corner adds once).
    const ax = n[a] + x, ay = n[a + 1] + y, az = n[a + 2] + z;
    const bx = n[b] + x, by = n[b + 1] + y, bz = n[b + 2] + z;
    const cx = n[c] + x, cy = n[c + 1] + y, cz = n[c + 2] + z;
    n[a] = ax; n[a + 1] = ay; n[a + 2] = az;
    n[b] = bx; n[b + 1] = by; n[b + 2] = bz;
    n[c] = cx; n[c + 1] = cy; n[c + 2] = cz;
  }
  for (let v = 0; v < n.length; v += 3) {
    const x = n[v], y = n[v + 1], z = n[v + 2];
    const s = 1 / (Math.sqrt(x * x + y * y + z * z) || 1);
    n[v] = x * s; n[v + 1] = y * s; n[v + 2] = z * s;
  }
  return n;
}
