// Test helper: the distance from a point to a polygon mesh (each face fanned from its corner 0), for strands that
// must lie on a card. Header-only: shared by cards_test.cpp and manifold_split_test.cpp.
#pragma once
#include <algorithm>

#include "hairtubes/mesh.h"

namespace meshdist {

using hairtubes::PolyMesh;
using hairtubes::Vec3;

// Distance from p to triangle (a, b, c) (Ericson's closest-point regions).
inline double pointTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

inline double distanceToMesh(const PolyMesh& m, const Vec3& p) {
  double best = 1e300;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    for (size_t i = 1; i + 1 < m.faceSize(f); ++i)
      best = std::min(best, pointTriangle(p, m.positions[v[0]], m.positions[v[i]], m.positions[v[i + 1]]));
  }
  return best;
}

// The same over the surface as the pipeline reads it (isolines.h): each face the fan of its vertex average, so a
// non-planar quad's strands lie on it exactly.
inline double distanceToFannedMesh(const PolyMesh& m, const Vec3& p) {
  double best = 1e300;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    const Vec3 c = faceCenter(m, f);
    for (size_t i = 0; i < n; ++i) best = std::min(best, pointTriangle(p, c, m.positions[v[i]], m.positions[v[(i + 1) % n]]));
  }
  return best;
}

}  // namespace meshdist
