// Cross-section rings of one tube and its medial axis (docs/method.md §4 spacing, §5 open ends and cards, §6
// resampling, winding and alignment). The building blocks (resampling, shifts, N auto) are in
// ring_alignment.cpp.
//
// Conventions fixed here:
// - Winding: every closed ring's vector area points along the medial tangent (root → tip).
// - Ring 0's start (and the start of a ring after a pole): the point furthest along the world axis least
//   aligned with the tangent, projected perpendicular to it (no trig, deterministic). Every later ring
//   starts at the fractional arc position that best matches the previous ring (bestCyclicShift).
// - Cards: the end rings are the arcs at values ε and 1 − ε, ε the first of 0.001, 0.002, 0.004 … 0.064
//   whose level set is one open arc; interior values are spread over [ε₀, 1 − ε₁].
// - Open ends: bad level sets (not one closed loop) below 0.1 next to an open root, or above 0.9 next to
//   an open tip, are dropped and the gap to the boundary loop is filled by interpolated rings (§5); the
//   field's validity test (§3) already guarantees single loops in [0.1, 0.9]. Anything else is an error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "hairtubes/rings.h"

namespace hairtubes {
namespace {

// A closed polyline on the surface; tri[i] is the fan triangle holding segment i → i+1 (barycentrics are
// recomputed by locate(), only face and corner are used).
struct SurfLoop {
  std::vector<Vec3> pts;
  std::vector<SurfacePoint> tri;
  std::vector<double> cum;  // cumulative arc length, size pts.size() + 1
  double length = 0;
  bool pole = false, flat = false;
  size_t arcLast = 0;  // flat: index of the arc's far end in pts (the arc is pts[0..arcLast])
};

void finishLoop(SurfLoop& L) {
  const size_t m = L.pts.size();
  L.cum.assign(m + 1, 0.0);
  for (size_t i = 0; i < m; ++i) L.cum[i + 1] = L.cum[i] + (L.pts[i + 1 == m ? 0 : i + 1] - L.pts[i]).norm();
  L.length = L.cum[m];
}

// Barycentrics of p (on or near the plane) in fan triangle t: least squares in the triangle's frame.
SurfacePoint locateIn(const PolyMesh& mesh, SurfacePoint t, const Vec3& p) {
  const uint32_t* v = mesh.face(t.face);
  const size_t n = mesh.faceSize(t.face);
  const Vec3 c = faceCenter(mesh, t.face);
  const Vec3 e1 = mesh.positions[v[t.corner]] - c, e2 = mesh.positions[v[(t.corner + 1) % n]] - c;
  const Vec3 d = p - c;
  const double g11 = e1.squaredNorm(), g12 = e1.dot(e2), g22 = e2.squaredNorm();
  const double r1 = e1.dot(d), r2 = e2.dot(d);
  const double det = g11 * g22 - g12 * g12;
  if (det > 1e-14 * g11 * g22 && det > 0) {
    t.b1 = (g22 * r1 - g12 * r2) / det;
    t.b2 = (g11 * r2 - g12 * r1) / det;
  } else if (g11 >= g22 && g11 > 0) {  // degenerate (sliver) triangle: project on its longer spoke
    t.b1 = r1 / g11;
    t.b2 = 0;
  } else if (g22 > 0) {
    t.b1 = 0;
    t.b2 = r2 / g22;
  } else {
    t.b1 = t.b2 = 0;
  }
  return t;
}

// upper_bound(cum, s): the first index i with s < cum[i] (cum.size() if none), found by a walk from `hint`, the
// answer for the previous sample (samples come in arc order, a few segments apart). s < cum[i] is false then
// true along cum (non-decreasing: no NaN, as the caller checked the total length), so the walk stops where
// the binary search does, whatever s is.
size_t upperBoundFrom(const std::vector<double>& cum, double s, size_t hint) {
  size_t i = std::min(hint, cum.size());
  while (i > 0 && s < cum[i - 1]) --i;
  while (i < cum.size() && !(s < cum[i])) ++i;
  return i;
}

// Point at arc fraction u (wrapped to [0,1)) of the loop; its SurfacePoint when `where` is non-null. `hint`:
// see upperBoundFrom, updated.
Vec3 sampleLoop(const PolyMesh& mesh, const SurfLoop& L, double u, SurfacePoint* where, size_t& hint) {
  const size_t m = L.pts.size();
  if (L.pole || m == 1 || !(L.length > 0)) {
    if (where) *where = locateIn(mesh, L.tri[0], L.pts[0]);
    return L.pts[0];
  }
  u -= std::floor(u);
  const double s = u * L.length;
  size_t seg = hint = upperBoundFrom(L.cum, s, hint);
  seg = seg == 0 ? 0 : std::min(seg - 1, m - 1);
  const double len = L.cum[seg + 1] - L.cum[seg];
  const double frac = len > 0 ? std::min(1.0, std::max(0.0, (s - L.cum[seg]) / len)) : 0.0;
  const Vec3 p = (1 - frac) * L.pts[seg] + frac * L.pts[seg + 1 == m ? 0 : seg + 1];
  if (where) *where = locateIn(mesh, L.tri[seg], p);
  return p;
}

// n samples starting at arc fraction `start`, walking in direction dir (±1).
std::vector<Vec3> samplePoints(const PolyMesh& mesh, const SurfLoop& L, int n, double start, int dir,
                               std::vector<SurfacePoint>* where) {
  std::vector<Vec3> pts(static_cast<size_t>(n));
  if (where) where->resize(size_t(n));
  size_t hint = 0;
  for (int j = 0; j < n; ++j)
    pts[size_t(j)] = sampleLoop(mesh, L, start + dir * double(j) / double(n), where ? &(*where)[size_t(j)] : nullptr, hint);
  return pts;
}

Vec3 mean(const std::vector<Vec3>& pts) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : pts) c += p;
  return pts.empty() ? c : Vec3(c / double(pts.size()));
}

SurfLoop loopFromIsoline(const Isoline& iso) {
  SurfLoop L;
  L.pts = iso.points;
  L.tri = iso.where;
  finishLoop(L);
  return L;
}

SurfLoop loopFromIsoline(Isoline&& iso) {
  SurfLoop L;
  L.pts = std::move(iso.points);
  L.tri = std::move(iso.where);
  finishLoop(L);
  return L;
}

// A card arc out and back (§5), the same polyline as resampleOpenAsFlat.
SurfLoop flatFromArc(const Isoline& iso) {
  SurfLoop L;
  L.flat = true;
  const size_t m = iso.points.size();
  L.pts = iso.points;
  L.tri.assign(iso.where.begin(), iso.where.end() - (m >= 2 ? 1 : 0));  // segments 0 … m−2
  for (size_t k = m - 1; k >= 1 && m >= 2; --k) {
    if (k < m - 1) L.pts.push_back(iso.points[k]);
    L.tri.push_back(iso.where[k - 1]);  // segment p_k → p_{k−1} lies in forward segment k−1's triangle
  }
  if (m < 2) L.tri = iso.where;
  L.arcLast = m - 1;
  finishLoop(L);
  return L;
}

SurfLoop poleLoop(const PolyMesh& mesh, uint32_t vertex) {
  SurfLoop L;
  L.pole = true;
  L.pts = {mesh.positions[vertex]};
  SurfacePoint sp;
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* v = mesh.face(f);
    for (uint32_t i = 0; i < mesh.faceSize(f); ++i)
      if (v[i] == vertex) { sp.face = uint32_t(f); sp.corner = i; sp.b1 = 1; f = mesh.faceCount() - 1; break; }
  }
  L.tri = {sp};
  finishLoop(L);
  return L;
}

// The boundary loop (ordered vertices) as a surface loop: each edge's triangle is the fan triangle of the
// face that owns that boundary edge.
bool boundaryLoop(const PolyMesh& mesh, const std::vector<uint32_t>& loop, SurfLoop& L) {
  const size_t m = loop.size();
  struct E { uint32_t a, b; size_t i; };
  std::vector<E> edges;
  for (size_t i = 0; i < m; ++i) {
    const uint32_t a = loop[i], b = loop[(i + 1) % m];
    if (a >= mesh.vertexCount() || b >= mesh.vertexCount()) return false;
    edges.push_back({std::min(a, b), std::max(a, b), i});
  }
  auto less = [](const E& x, const E& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; };
  std::sort(edges.begin(), edges.end(), less);
  L.pts.resize(m);
  L.tri.assign(m, SurfacePoint{});
  std::vector<char> found(m, 0), onLoop(mesh.vertexCount(), 0);
  for (uint32_t a : loop) onLoop[a] = 1;  // only an edge between two loop vertices can be a loop edge
  size_t left = m;
  for (size_t f = 0; f < mesh.faceCount() && left > 0; ++f) {  // each edge takes its first face: stop when all have one
    const uint32_t* v = mesh.face(f);
    const uint32_t n = uint32_t(mesh.faceSize(f));
    for (uint32_t c = 0; c < n; ++c) {
      const uint32_t a = v[c], b = v[c + 1 == n ? 0 : c + 1];
      if (!onLoop[a] || !onLoop[b]) continue;
      const E key{std::min(a, b), std::max(a, b), 0};
      auto it = std::lower_bound(edges.begin(), edges.end(), key, less);
      for (; it != edges.end() && it->a == key.a && it->b == key.b; ++it) {
        if (found[it->i]) continue;
        found[it->i] = 1;
        --left;
        L.tri[it->i] = SurfacePoint{uint32_t(f), c, 0, 0};
      }
    }
  }
  for (size_t i = 0; i < m; ++i) {
    if (!found[i]) return false;
    L.pts[i] = mesh.positions[loop[i]];
  }
  finishLoop(L);
  return true;
}

// Closed loops shorter than `fraction` of the level's longest closed loop dropped (TubeField::smallLoops).
void dropSmallLoops(std::vector<Isoline>& lines, double fraction) {
  double longest = 0;
  for (const Isoline& l : lines)
    if (l.closed) longest = std::max(longest, l.length());
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [&](const Isoline& l) { return l.closed && l.length() < fraction * longest; }),
              lines.end());
}

// One traced level set and whether it is usable as a ring (one closed loop; one open arc for cards).
struct Level {
  double value = 0;
  bool good = false;
  size_t loops = 0, open = 0;
  SurfLoop loop;
  std::vector<Isoline> isolines;
};

// keepIsolines false: the level's curve moves into its loop (lv.isolines keeps the counts' worth, not the points).
Level traceLevel(const PolyMesh& mesh, const Eigen::VectorXd& values, const FaceRanges& ranges, double v,
                 bool card, double smallLoops = 0, bool keepIsolines = true) {
  Level lv;
  lv.value = v;
  lv.isolines = traceIsolines(mesh, values, v, ranges);
  if (smallLoops > 0 && !card) dropSmallLoops(lv.isolines, smallLoops);
  lv.loops = lv.isolines.size();
  for (const Isoline& iso : lv.isolines) lv.open += iso.closed ? 0 : 1;
  if (lv.loops != 1) return lv;
  const Isoline& iso = lv.isolines[0];
  if (card) {
    lv.good = !iso.closed && iso.points.size() >= 2;
    if (lv.good) lv.loop = flatFromArc(iso);
  } else {
    lv.good = iso.closed && iso.points.size() >= 3;
    if (lv.good) lv.loop = keepIsolines ? loopFromIsoline(iso) : loopFromIsoline(std::move(lv.isolines[0]));
  }
  if (lv.good && !(lv.loop.length > 0)) lv.good = false;
  return lv;
}

std::string describe(const Level& lv) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "level set %.4f has %zu curve(s), %zu open", lv.value, lv.loops, lv.open);
  return buf;
}

// Canonical direction perpendicular to the tangent: the world axis least aligned with it, projected.
Vec3 canonicalAxis(const Vec3& tangent) {
  Vec3 t = tangent.norm() > 0 ? Vec3(tangent.normalized()) : Vec3(0, 0, 1);
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(t[i]) < std::abs(t[k])) k = i;
  Vec3 e = Vec3::Zero();
  e[k] = 1;
  return e - e.dot(t) * t;
}

// Fractional sample index in [0, n) maximising dot(p − c, axis): argmax refined by a parabola.
double argmaxAlong(const std::vector<Vec3>& pts, const Vec3& c, const Vec3& axis) {
  const size_t n = pts.size();
  size_t best = 0;
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i) {
    d[i] = (pts[i] - c).dot(axis);
    if (d[i] > d[best]) best = i;
  }
  const double dm = d[(best + n - 1) % n], d0 = d[best], dp = d[(best + 1) % n];
  const double den = dm - 2 * d0 + dp;
  double delta = den < 0 ? 0.5 * (dm - dp) / den : 0;
  delta = std::min(0.5, std::max(-0.5, delta));
  double s = double(best) + delta;
  if (s < 0) s += double(n);
  return s;
}

// Twist diagnostic of the step A → B: rotation of the start point about the centroid step (degrees).
double stepTwistDegrees(const Ring& A, const Ring& B) {
  Vec3 t = B.centroid - A.centroid;
  if (!(t.norm() > 0)) return 0;
  t.normalize();
  Vec3 u = A.points[0] - A.centroid, w = B.points[0] - B.centroid;
  u -= u.dot(t) * t;
  w -= w.dot(t) * t;
  if (!(u.norm() > 0) || !(w.norm() > 0)) return 0;
  return std::atan2(u.cross(w).norm(), u.dot(w)) * (180 / 3.14159265358979323846);  // diagnostic only
}

Level tracePeriodicLevel(const PolyMesh& mesh, const Eigen::VectorXd& values, double v) {
  Level lv;
  lv.value = v;
  lv.isolines = tracePeriodicIsolines(mesh, values, v);
  lv.loops = lv.isolines.size();
  for (const Isoline& iso : lv.isolines) lv.open += iso.closed ? 0 : 1;
  if (lv.loops != 1) return lv;
  lv.good = lv.isolines[0].closed && lv.isolines[0].points.size() >= 3;
  if (lv.good) lv.loop = loopFromIsoline(lv.isolines[0]);
  if (lv.good && !(lv.loop.length > 0)) lv.good = false;
  return lv;
}

// N: the isolines parameter, or with "auto" the count from the dense path's length, girth and turning (§4).
int ringCount(const RingParams& params, const std::vector<Vec3>& path, double meanCirc,
              std::vector<std::string>& warnings) {
  int N = params.isolines;
  if (params.autoIsolines) {
    if (meanCirc > 0) N = autoRingCount(path, meanCirc, params.maxTurnDegrees);
    else warnings.push_back("N auto: no usable dense level set, using count " + std::to_string(N));
    if (N < 3) N = 3;
  }
  return N;
}

// Arclength spacing needs one loop at every dense value; without them it falls back to isovalue spacing, saying so.
bool arclengthSpacing(const RingParams& params, bool denseOk, const std::string& denseWhy,
                      std::vector<std::string>& warnings) {
  if (params.spacing != Spacing::Arclength) return false;
  if (denseOk) return true;
  warnings.push_back("arclength spacing needs one loop at every dense value (" + denseWhy +
                     "); fell back to isovalue spacing");
  return false;
}

// A ring tube: periodic field θ in [0, 1), N closed level sets, the sequence wraps (rings.h).
Result<RingSet> buildPeriodicRings(const PolyMesh& mesh, const Eigen::VectorXd& values, const RingParams& params) {
  using R = Result<RingSet>;
  const int n = params.pointsPerRing;
  RingSet out;
  out.periodic = true;
  auto centroidOf = [&](const SurfLoop& L) { return mean(samplePoints(mesh, L, n, 0, 1, nullptr)); };

  // Dense closed path of centroids at j/D (arclength spacing, N auto).
  const bool needDense = params.spacing == Spacing::Arclength || params.autoIsolines;
  std::vector<Vec3> path;
  std::vector<double> pathValue;
  bool denseOk = true;
  std::string denseWhy;
  double meanCirc = 0;
  if (needDense) {
    const int D = params.denseValues;
    for (int j = 0; j < D; ++j) {
      Level lv = tracePeriodicLevel(mesh, values, double(j) / double(D));
      if (!lv.good) {
        if (denseOk) { denseOk = false; denseWhy = describe(lv); }
        continue;
      }
      path.push_back(centroidOf(lv.loop));
      pathValue.push_back(lv.value);
      meanCirc += lv.loop.length;
    }
    if (!path.empty()) {
      meanCirc /= double(path.size());
      path.push_back(path.front());  // the path closes
      pathValue.push_back(pathValue.front() + 1);
    } else {
      denseOk = false;
    }
  }
  const int N = ringCount(params, path, meanCirc, out.warnings);
  bool arclength = arclengthSpacing(params, denseOk, denseWhy, out.warnings);
  std::vector<double> S(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) S[i] = S[i - 1] + (path[i] - path[i - 1]).norm();
  if (arclength && !(path.size() >= 2 && S.back() > 0)) arclength = false;

  std::vector<SurfLoop> loops(static_cast<size_t>(N));
  std::vector<double> ringValue(static_cast<size_t>(N));
  for (int k = 0; k < N; ++k) {
    double v = double(k) / double(N);
    if (arclength && k > 0) {
      const double target = S.back() * double(k) / double(N) + S[0];
      size_t i = size_t(std::upper_bound(S.begin(), S.end(), target) - S.begin());
      i = std::min(std::max<size_t>(i, 1), S.size() - 1);
      const double len = S[i] - S[i - 1];
      const double a = len > 0 ? (target - S[i - 1]) / len : 0;
      v = (1 - a) * pathValue[i - 1] + a * pathValue[i];
      v -= std::floor(v);
    }
    ringValue[size_t(k)] = v;
    Level lv = tracePeriodicLevel(mesh, values, v);
    for (Isoline& iso : lv.isolines) {
      out.tracedIsolines.push_back(std::move(iso));
      out.tracedKept.push_back(lv.good ? 1 : 0);
    }
    if (!lv.good)
      return R::failure(Status::error(lv.loops > 1 ? StatusCode::UnsupportedTopology : StatusCode::NoValidField,
                                      "ring " + std::to_string(k) + ": " + describe(lv) + " (a ring needs one closed loop)"));
    loops[size_t(k)] = std::move(lv.loop);
  }

  // Winding along the closed medial tangent, alignment ring to ring (§6). fwd[k]: ring k's samples from 0
  // forward, for its centroid, its vector area and (winding forward) its unshifted points.
  std::vector<Vec3> c0(static_cast<size_t>(N));
  std::vector<std::vector<Vec3>> fwd(static_cast<size_t>(N));
  for (int k = 0; k < N; ++k) {
    fwd[size_t(k)] = samplePoints(mesh, loops[size_t(k)], n, 0, 1, nullptr);
    c0[size_t(k)] = mean(fwd[size_t(k)]);
  }
  out.rings.assign(size_t(N), Ring{});
  std::vector<int> dir(size_t(N), 1);
  std::vector<double> shift(size_t(N), 0.0);
  for (int k = 0; k < N; ++k) {
    const SurfLoop& L = loops[size_t(k)];
    Vec3 t = c0[size_t((k + 1) % N)] - c0[size_t((k + N - 1) % N)];
    const int d = loopVectorArea(fwd[size_t(k)]).dot(t) >= 0 ? 1 : -1;
    const std::vector<Vec3> pts0 = d == 1 ? std::move(fwd[size_t(k)]) : samplePoints(mesh, L, n, 0, d, nullptr);
    dir[size_t(k)] = d;
    shift[size_t(k)] = k > 0 ? bestCyclicShift(out.rings[size_t(k - 1)].points, pts0)
                             : argmaxAlong(pts0, mean(pts0), canonicalAxis(t));
    Ring& ring = out.rings[size_t(k)];
    ring.value = ringValue[size_t(k)];
    ring.points = samplePoints(mesh, L, n, d * shift[size_t(k)] / double(n), d, &ring.where);
  }
  // Close the loop: ring 0 against ring N−1. The residual δ (samples, in (−n/2, n/2]) would be a jump at the
  // seam; moving ring k's start back by k·δ/N leaves δ/N at every step instead.
  double delta = bestCyclicShift(out.rings[size_t(N - 1)].points, out.rings[0].points);
  if (delta > 0.5 * n) delta -= double(n);
  out.diagnostics.seamResidualSamples = delta;
  for (int k = 1; k < N && delta != 0; ++k) {
    Ring& ring = out.rings[size_t(k)];
    const double s = shift[size_t(k)] - double(k) * delta / double(N);
    ring.points = samplePoints(mesh, loops[size_t(k)], n, dir[size_t(k)] * s / double(n), dir[size_t(k)], &ring.where);
  }

  for (Ring& ring : out.rings) {
    ring.centroid = mean(ring.points);
    out.medialAxis.push_back(ring.centroid);
  }
  double sum = 0, sum2 = 0;
  for (int k = 0; k < N; ++k) {
    const Ring &A = out.rings[size_t(k)], &B = out.rings[size_t((k + 1) % N)];
    const double d = (B.centroid - A.centroid).norm();
    sum += d;
    sum2 += d * d;
    out.diagnostics.maxTwistDegrees = std::max(out.diagnostics.maxTwistDegrees, stepTwistDegrees(A, B));
  }
  const double m = sum / double(N);
  out.diagnostics.spacingCV = m > 0 ? std::sqrt(std::max(0.0, sum2 / double(N) - m * m)) / m : 0;
  return R::success(std::move(out));
}

}  // namespace

Result<RingSet> buildRings(const PolyMesh& mesh, const TubeField& field, const RingParams& params) {
  using R = Result<RingSet>;
  auto fail = [](StatusCode c, const std::string& m) { return R::failure(Status::error(c, m)); };
  const int n = params.pointsPerRing;
  if (n < 4 || n > 4096) return fail(StatusCode::InvalidArgument, "pointsPerRing must be in [4, 4096]");
  if (!params.autoIsolines && (params.isolines < 3 || params.isolines > 4096))
    return fail(StatusCode::InvalidArgument, "rings count must be in [3, 4096]");
  if (params.denseValues < 2 || params.denseValues > 100000)
    return fail(StatusCode::InvalidArgument, "denseValues must be in [2, 100000]");
  if (mesh.faceCount() == 0) return fail(StatusCode::EmptyMesh, "tube has no faces");
  const Eigen::VectorXd& values = field.values;
  if (size_t(values.size()) != mesh.vertexCount())
    return fail(StatusCode::InvalidArgument, "field has " + std::to_string(values.size()) + " values for " +
                                                 std::to_string(mesh.vertexCount()) + " vertices");
  if (!values.allFinite()) return fail(StatusCode::NoValidField, "field has non-finite values");
  switch (field.tubeClass) {
    case TubeClass::Ring: return buildPeriodicRings(mesh, values, params);
    case TubeClass::Branching: return fail(StatusCode::UnsupportedTopology, "no rings for a branching tube");
    case TubeClass::NonManifold: return fail(StatusCode::UnsupportedTopology, "no rings for a non-manifold tube");
    default: break;
  }
  const bool card = field.tubeClass == TubeClass::Card;

  RingSet out;
  FaceRanges ranges = faceRanges(mesh, values);  // one pass; every level set below reuses it
  indexFaceRanges(ranges);
  // --- End rings (§5) ---
  SurfLoop endLoop[2];
  bool open[2] = {false, false};
  double endValue[2] = {0, 1};
  if (card) {
    for (int e = 0; e < 2; ++e) {
      bool ok = false;
      for (double eps = 0.001; eps < 0.065 && !ok; eps *= 2) {
        Level lv = traceLevel(mesh, values, ranges, e == 0 ? eps : 1 - eps, true);
        if (lv.good) { endLoop[e] = std::move(lv.loop); endValue[e] = lv.value; ok = true; }
      }
      if (!ok) return fail(StatusCode::NoValidField, std::string("card: no single open arc near the ") + (e ? "tip" : "root"));
    }
  } else {
    bool assigned[2] = {false, false};
    for (int i = 0; i < 2; ++i) {
      const std::vector<uint32_t>& loop = field.endLoop[i];
      if (loop.empty()) continue;
      double mv = 0;
      for (uint32_t v : loop) mv += Eigen::Index(v) < values.size() ? values[Eigen::Index(v)] : 0;
      mv /= double(loop.size());
      const int e = mv < 0.5 ? 0 : 1;  // assign loops to ends by their mean value (§5)
      if (assigned[e]) return fail(StatusCode::UnsupportedTopology, std::string("two boundary loops at the ") + (e ? "tip" : "root"));
      assigned[e] = true;
      if (!boundaryLoop(mesh, loop, endLoop[e]) || loop.size() < 3)
        return fail(StatusCode::InvalidArgument, "boundary loop is not made of mesh edges");
      open[e] = true;
    }
    for (int e = 0; e < 2; ++e) {
      if (open[e]) continue;
      Eigen::Index best = 0;  // the extreme vertex, lowest index on ties
      for (Eigen::Index v = 1; v < values.size(); ++v)
        if (e == 0 ? values[v] < values[best] : values[v] > values[best]) best = v;
      endLoop[e] = poleLoop(mesh, uint32_t(best));
    }
  }
  auto droppable = [&](double v) { return !card && ((v < 0.1 && open[0]) || (v > 0.9 && open[1])); };
  auto centroidOf = [&](const SurfLoop& L) { return L.pole ? L.pts[0] : mean(samplePoints(mesh, L, n, 0, 1, nullptr)); };

  // --- Dense path (arclength spacing and N auto, §4) ---
  const bool needDense = params.spacing == Spacing::Arclength || params.autoIsolines;
  std::vector<Vec3> path;
  std::vector<double> pathValue;
  bool denseOk = true;
  std::string denseWhy;
  double meanCirc = 0;
  if (needDense) {
    const int D = params.denseValues;
    path.push_back(centroidOf(endLoop[0]));
    pathValue.push_back(endValue[0]);
    size_t good = 0;
    for (int j = 0; j < D; ++j) {
      const double v = endValue[0] + (double(j) + 0.5) / double(D) * (endValue[1] - endValue[0]);
      Level lv = traceLevel(mesh, values, ranges, v, card, field.smallLoops, false);  // only its loop is used
      if (!lv.good) {
        if (!droppable(v) && denseOk) { denseOk = false; denseWhy = describe(lv); }
        continue;
      }
      path.push_back(centroidOf(lv.loop));
      pathValue.push_back(v);
      meanCirc += lv.loop.length;
      ++good;
    }
    path.push_back(centroidOf(endLoop[1]));
    pathValue.push_back(endValue[1]);
    if (good) meanCirc /= double(good);
    else { denseOk = false; if (denseWhy.empty()) denseWhy = "no dense level set is a single loop"; }
  }

  const int N = ringCount(params, path, meanCirc, out.warnings);

  // --- Interior values ---
  std::vector<double> ringValue(static_cast<size_t>(N));
  ringValue[0] = endValue[0];
  ringValue[size_t(N - 1)] = endValue[1];
  bool arclength = arclengthSpacing(params, denseOk, denseWhy, out.warnings);
  std::vector<double> S(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) S[i] = S[i - 1] + (path[i] - path[i - 1]).norm();
  if (arclength && !(path.size() >= 2 && S.back() > 0)) {
    out.warnings.push_back("arclength spacing: the medial path has zero length; fell back to isovalue spacing");
    arclength = false;
  }
  for (int k = 1; k <= N - 2; ++k) {
    double v;
    if (arclength) {
      // Invert arc length → value by linear interpolation along the dense centroid path.
      const double target = S.back() * double(k) / double(N - 1);
      size_t i = size_t(std::upper_bound(S.begin(), S.end(), target) - S.begin());
      i = std::min(std::max<size_t>(i, 1), S.size() - 1);
      const double len = S[i] - S[i - 1];
      const double a = len > 0 ? (target - S[i - 1]) / len : 0;
      v = (1 - a) * pathValue[i - 1] + a * pathValue[i];
    } else {
      const double x = (double(k - 1) + 0.5) / double(N - 2);  // the paper's (k+½)/(N−2), k from 0
      v = card ? endValue[0] + x * (endValue[1] - endValue[0]) : x;
    }
    ringValue[size_t(k)] = v;
  }

  // --- Trace the interior level sets, drop bad ones next to open ends (§5) ---
  std::vector<SurfLoop> loops(static_cast<size_t>(N));
  std::vector<char> real(size_t(N), 1);
  loops[0] = std::move(endLoop[0]);
  loops[size_t(N - 1)] = std::move(endLoop[1]);
  int lo = 0, hi = N - 1;  // rings 1..lo and hi..N−2 are interpolated
  for (int k = 1; k <= N - 2; ++k) {
    Level lv = traceLevel(mesh, values, ranges, ringValue[size_t(k)], card, field.smallLoops);
    for (Isoline& iso : lv.isolines) {
      out.tracedIsolines.push_back(std::move(iso));
      out.tracedKept.push_back(lv.good ? 1 : 0);
    }
    if (lv.good) { loops[size_t(k)] = std::move(lv.loop); continue; }
    const double v = lv.value;
    if (droppable(v) && v < 0.5) lo = std::max(lo, k);
    else if (droppable(v)) hi = std::min(hi, k);
    else
      return fail(lv.loops > 1 ? StatusCode::UnsupportedTopology : StatusCode::NoValidField,
                  "ring " + std::to_string(k) + ": " + describe(lv) + (card ? " (a card needs one open arc)" : " (a ring needs one closed loop)"));
    ++out.diagnostics.droppedOpenIsolines;
  }
  for (int k = 1; k <= lo; ++k) real[size_t(k)] = 0;
  for (int k = hi; k <= N - 2; ++k) real[size_t(k)] = 0;

  // --- Winding (§6): vector area along the medial tangent ---
  // fwd[k]: ring k's samples from 0 forward, for its centroid, its vector area and (winding forward) its
  // unshifted points; empty for a pole.
  std::vector<Vec3> c0(size_t(N), Vec3::Zero());
  std::vector<std::vector<Vec3>> fwd(static_cast<size_t>(N));
  std::vector<int> realIdx;
  for (int k = 0; k < N; ++k) {
    if (!real[size_t(k)]) continue;
    realIdx.push_back(k);
    const SurfLoop& L = loops[size_t(k)];
    if (L.pole) { c0[size_t(k)] = L.pts[0]; continue; }
    fwd[size_t(k)] = samplePoints(mesh, L, n, 0, 1, nullptr);
    c0[size_t(k)] = mean(fwd[size_t(k)]);
  }
  auto tangentAt = [&](size_t r) {
    const size_t a = r == 0 ? 0 : r - 1, b = std::min(r + 1, realIdx.size() - 1);
    Vec3 t = c0[size_t(realIdx[b])] - c0[size_t(realIdx[a])];
    if (!(t.norm() > 0)) t = c0[size_t(realIdx.back())] - c0[size_t(realIdx.front())];
    return t;
  };

  out.rings.assign(size_t(N), Ring{});
  const std::vector<Vec3>* prevPts = nullptr;
  Vec3 prevStart = Vec3::Zero(), prevEnd = Vec3::Zero();  // cards: the previous arc's oriented endpoints
  bool havePrevArc = false;
  for (size_t r = 0; r < realIdx.size(); ++r) {
    const int k = realIdx[r];
    const SurfLoop& L = loops[size_t(k)];
    Ring& ring = out.rings[size_t(k)];
    ring.value = ringValue[size_t(k)];
    const Vec3 t = tangentAt(r);
    if (L.pole) {
      ring.pole = true;
      SurfacePoint sp;
      size_t hint = 0;
      const Vec3 p = sampleLoop(mesh, L, 0, &sp, hint);
      ring.points.assign(size_t(n), p);
      ring.where.assign(size_t(n), sp);
      prevPts = nullptr;  // a pole has no start: the next ring starts canonically
      continue;
    }
    if (L.flat) {
      // Orient the arc by matching endpoints to the previous arc (zero vector area, §5); start u = 0 is
      // the arc's first point, u = ½ its last (then the walk runs back along the arc).
      ring.flat = true;
      const Vec3 a = L.pts[0], b = L.pts[L.arcLast];
      bool reverse;
      if (havePrevArc) {
        reverse = (a - prevEnd).squaredNorm() + (b - prevStart).squaredNorm() <
                  (a - prevStart).squaredNorm() + (b - prevEnd).squaredNorm();
      } else {
        const Vec3 axis = canonicalAxis(t);
        reverse = (b - a).dot(axis) > 0;
      }
      const double start = reverse ? L.cum[L.arcLast] / L.length : 0.0;
      ring.points = samplePoints(mesh, L, n, start, 1, &ring.where);
      ring.arc.assign(L.pts.begin(), L.pts.begin() + std::ptrdiff_t(L.arcLast + 1));
      ring.arcWhere.assign(L.tri.begin(), L.tri.begin() + std::ptrdiff_t(L.arcLast));  // forward segment i
      if (reverse) {
        std::reverse(ring.arc.begin(), ring.arc.end());
        std::reverse(ring.arcWhere.begin(), ring.arcWhere.end());
      }
      prevStart = reverse ? b : a;
      prevEnd = reverse ? a : b;
      havePrevArc = true;
      continue;
    }
    const int dir = loopVectorArea(fwd[size_t(k)]).dot(t) >= 0 ? 1 : -1;
    const std::vector<Vec3> pts0 = dir == 1 ? std::move(fwd[size_t(k)]) : samplePoints(mesh, L, n, 0, -1, nullptr);
    double shift;
    if (prevPts) shift = bestCyclicShift(*prevPts, pts0);
    else shift = argmaxAlong(pts0, mean(pts0), canonicalAxis(t));
    ring.points = samplePoints(mesh, L, n, dir * shift / double(n), dir, &ring.where);
    prevPts = &ring.points;
  }

  // --- Interpolated rings between the boundary loop and the last good level set (§5) ---
  for (int k = 0; k < N; ++k) {
    if (real[size_t(k)]) continue;
    int a = k, b = k;
    while (!real[size_t(a)]) --a;
    while (!real[size_t(b)]) ++b;
    const Ring &A = out.rings[size_t(a)], &B = out.rings[size_t(b)];
    Ring& ring = out.rings[size_t(k)];
    ring.value = ringValue[size_t(k)];
    ring.interpolated = true;
    const double den = B.value - A.value;
    const double w = den != 0 ? (ring.value - A.value) / den : double(k - a) / double(b - a);
    ring.points.resize(size_t(n));
    ring.where.resize(size_t(n));
    for (size_t j = 0; j < size_t(n); ++j) {
      ring.points[j] = (1 - w) * A.points[j] + w * B.points[j];
      ring.where[j] = w < 0.5 ? A.where[j] : B.where[j];  // approximate: the nearer real ring's surface point
    }
    ++out.diagnostics.interpolatedRings;
  }

  // --- Medial axis and diagnostics ---
  for (Ring& ring : out.rings) {
    ring.centroid = mean(ring.points);
    out.medialAxis.push_back(ring.centroid);
  }
  double sum = 0, sum2 = 0;
  for (int k = 0; k + 1 < N; ++k) {
    const double d = (out.medialAxis[size_t(k + 1)] - out.medialAxis[size_t(k)]).norm();
    sum += d;
    sum2 += d * d;
  }
  const double m = sum / double(N - 1);
  out.diagnostics.spacingCV = m > 0 ? std::sqrt(std::max(0.0, sum2 / double(N - 1) - m * m)) / m : 0;
  for (int k = 0; k + 1 < N; ++k) {
    const Ring &A = out.rings[size_t(k)], &B = out.rings[size_t(k + 1)];
    if (A.pole || B.pole) continue;
    Vec3 t = B.centroid - A.centroid;
    if (!(t.norm() > 0)) continue;
    t.normalize();
    Vec3 u = A.points[0] - A.centroid, w = B.points[0] - B.centroid;
    u -= u.dot(t) * t;
    w -= w.dot(t) * t;
    if (!(u.norm() > 0) || !(w.norm() > 0)) continue;
    const double deg = std::atan2(u.cross(w).norm(), u.dot(w)) * (180 / 3.14159265358979323846);  // diagnostic only
    out.diagnostics.maxTwistDegrees = std::max(out.diagnostics.maxTwistDegrees, deg);
  }
  return R::success(std::move(out));
}

}  // namespace hairtubes
