// Local closest-point projection onto the tube surface (docs/method.md §6: smoothed outer strands are projected back,
// "searched locally from the face each point came from"). Each polygon is the fan of isolines.h (centre =
// vertex average, triangles (centre, corner i, corner i+1)), so the result is a SurfacePoint that UV and
// colour transfer can read. Only + − × ÷ (Ericson, Real-Time Collision Detection §5.1.5), so native and
// wasm agree bit for bit.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hairtubes/strands.h"

namespace hairtubes {
namespace {

struct TriHit {
  Vec3 q;
  double wb, wc;  // weights of b and c (a gets 1 − wb − wc)
};

TriHit closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  double t = l2 > 0 ? (p - a).dot(ab) / l2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  return {a + t * ab, t, 0};
}

TriHit closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const double cr = ab.cross(ac).squaredNorm();
  if (!(cr > 1e-24 * ab.squaredNorm() * ac.squaredNorm()) || !(cr > 0)) {
    // Degenerate (a sliver or a collapsed pole quad's fan): best of the three edges.
    const TriHit e0 = closestOnSegment(p, a, b);
    TriHit e1 = closestOnSegment(p, a, c);
    e1 = {e1.q, 0, e1.wb};
    TriHit e2 = closestOnSegment(p, b, c);
    e2 = {e2.q, 1 - e2.wb, e2.wb};
    const double d0 = (p - e0.q).squaredNorm(), d1 = (p - e1.q).squaredNorm(), d2 = (p - e2.q).squaredNorm();
    if (d0 <= d1 && d0 <= d2) return e0;
    return d1 <= d2 ? e1 : e2;
  }
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, v, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a + v * ab + w * ac, v, w};
}

// Closest point on face f's fan; updates `best` when strictly closer.
void testFace(const PolyMesh& mesh, uint32_t f, const Vec3& p, SurfaceHit& best, double& bestD2) {
  const uint32_t* v = mesh.face(f);
  const size_t n = mesh.faceSize(f);
  const Vec3 centre = faceCenter(mesh, f);
  for (size_t i = 0; i < n; ++i) {
    const TriHit h = closestOnTriangle(p, centre, mesh.positions[v[i]], mesh.positions[v[(i + 1) % n]]);
    const double d2 = (p - h.q).squaredNorm();
    if (d2 < bestD2) {
      bestD2 = d2;
      best.where = SurfacePoint{f, uint32_t(i), h.wb, h.wc};
      best.position = h.q;
    }
  }
}

}  // namespace

SurfaceHit closestSurfacePointNear(const PolyMesh& mesh, const FaceAdjacency& adjacency, const Vec3& p,
                                   uint32_t startFace) {
  SurfaceHit best;
  const size_t F = mesh.faceCount();
  if (startFace >= F || adjacency.start.size() != F + 1) return best;
  best.found = true;
  double bestD2 = std::numeric_limits<double>::infinity();
  // Fixed-capacity visited list (no heap): the walk is local, a few dozen faces at most.
  constexpr size_t kCap = 512;
  std::array<uint32_t, kCap> visited;
  size_t nVisited = 0;
  auto seen = [&](uint32_t f) { return std::find(visited.begin(), visited.begin() + nVisited, f) != visited.begin() + nVisited; };
  visited[nVisited++] = startFace;
  testFace(mesh, startFace, p, best, bestD2);
  // Grow from the best face while the distance improves: expand its neighbours; stop when the best face
  // is one already expanded (a local minimum of the distance over faces).
  uint32_t expand = startFace;
  for (;;) {
    for (uint32_t e = adjacency.start[expand]; e < adjacency.start[expand + 1]; ++e) {
      const uint32_t g = adjacency.neighbours[e];
      if (g >= F || seen(g) || nVisited == kCap) continue;
      visited[nVisited++] = g;
      testFace(mesh, g, p, best, bestD2);
    }
    if (best.where.face == expand || nVisited == kCap) break;
    expand = best.where.face;
  }
  best.distance = std::sqrt(bestD2);
  return best;
}

}  // namespace hairtubes
