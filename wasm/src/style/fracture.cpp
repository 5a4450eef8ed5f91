// Voronoi fracture (docs/method.md §10): cells in pattern space, their images on every ring, sub-tubes and their
// strands. The geometry (pattern space = the regular n-gon, the section metric) is explained in fracture.h.
//
// Determinism: everything here is +, −, ×, ÷, sqrt and floor, with angles through det::sincos only — libm's
// trigonometry differs between the native and the wasm builds, and sites, cells and strands are output.
#include <algorithm>
#include <cmath>

#include "hairtubes/detmath.h"
#include "hairtubes/fracture.h"
#include "hairtubes/rng.h"

namespace hairtubes {
namespace {

constexpr int kMaxCells = 256;
constexpr int kSiteCandidates = 10;                     // best-candidate sampling: candidates per site
constexpr uint64_t kSiteStream = 0x5EED517E5F4AC7ull;   // purpose of the random-site stream
constexpr uint64_t kCellHairStream = 0xC311A1125EEDull; // purpose of the per-cell inner-strand streams
constexpr double kMinReflexSine = 0.02;                 // sub-ring samples move onto image corners this sharp (~1°)
constexpr double kSameVertex = 1e-12;                   // pattern-space distance below which vertices merge

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// θ as a float strictly below 2π (as strands.cpp does: float(2π) rounds up past it).
float thetaToFloat(double theta) {
  float f = float(theta);
  if (!(double(f) < det::kTwoPi)) f = std::nextafter(float(det::kTwoPi), 0.0f);
  return f < 0 ? 0.0f : f;
}

// A point of pattern space in its wedge: q = α·e_j + β·e_{j+1}, α, β ≥ 0 (r = α + β).
struct WedgePoint {
  int j = 0;
  double alpha = 0, beta = 0;
};

// The regular n-gon of pattern space with its vertex table (built once per use, not per point).
class NGon {
 public:
  explicit NGon(int n) : n_(std::max(n, 0)), e_(size_t(n_)), d_(size_t(n_)) {
    for (int j = 0; j < n_; ++j) {
      double s, c;
      det::sincos(det::kTwoPi * double(j) / double(n_), s, c);
      e_[size_t(j)] = Vec2(c, s);
    }
    positiveWedges_ = n_ >= 3;
    for (int j = 0; j < n_; ++j) {
      d_[size_t(j)] = cross2(e_[size_t(j)], vertex(j + 1));
      positiveWedges_ = positiveWedges_ && d_[size_t(j)] > 0 && d_[size_t(j)] <= 1;
    }
  }
  int n() const { return n_; }
  const Vec2& vertex(int j) const { return e_[size_t(((j % n_) + n_) % n_)]; }
  const std::vector<Vec2>& vertices() const { return e_; }

  // q(r, θ): θ·n/2π = j + f, q = r·((1 − f)·e_j + f·e_{j+1}) — the split of θ strands.cpp uses for R_k(θ).
  Vec2 point(double r, double theta) const {
    if (n_ < 3) return Vec2::Zero();
    if (!std::isfinite(theta)) theta = 0;
    const double a = theta / det::kTwoPi * n_;
    const double fl = std::floor(a);
    const double f = a - fl;
    const int j = int(std::fmod(fl, double(n_)));
    return r * ((1 - f) * vertex(j) + f * vertex(j + 1));
  }

  // The wedge holding q: the first j whose coordinates are both ≥ 0; when rounding leaves none (q on a ray),
  // the least negative one, clamped. The origin is wedge 0 with α = β = 0.
  WedgePoint wedgeOf(const Vec2& q) const {
    // First the wedges whose coordinates can both be ≥ 0: with 0 < d ≤ 1 a cross product below −1e-300 divides
    // to a negative coordinate for sure, so a wedge is skipped before its divisions (one strand tries ~n/2).
    // The coordinates of a wedge tried are computed as below, so the wedge found is the same.
    if (positiveWedges_) {
      for (int j = 0; j < n_; ++j) {
        const Vec2& a = e_[size_t(j)];
        const Vec2& b = e_[size_t(j + 1 == n_ ? 0 : j + 1)];
        const double cb = cross2(q, b);
        if (cb < -1e-300) continue;
        const double ca = cross2(a, q);
        if (ca < -1e-300) continue;
        const double d = d_[size_t(j)];
        const double alpha = cb / d, beta = ca / d;
        if (std::min(alpha, beta) >= 0) return WedgePoint{j, alpha, beta};
      }
    }
    WedgePoint best;
    double bestMin = -HUGE_VAL;
    for (int j = 0; j < n_; ++j) {
      const Vec2& a = e_[size_t(j)];
      const Vec2& b = vertex(j + 1);
      const double d = cross2(a, b);
      const double alpha = cross2(q, b) / d, beta = cross2(a, q) / d;
      const double m = std::min(alpha, beta);
      if (m >= 0) return WedgePoint{j, alpha, beta};
      if (m > bestMin) {
        bestMin = m;
        best = WedgePoint{j, alpha, beta};
      }
    }
    best.alpha = std::max(0.0, best.alpha);
    best.beta = std::max(0.0, best.beta);
    return best;
  }

  void coordinates(const Vec2& q, double& r, double& theta) const {
    r = 0;
    theta = 0;
    if (n_ < 3 || !q.allFinite()) return;
    const WedgePoint w = wedgeOf(q);
    r = w.alpha + w.beta;
    if (!(r > 0)) {
      r = 0;
      return;
    }
    double a = double(w.j) + w.beta / r;
    if (a >= n_) a -= n_;
    theta = a / n_ * det::kTwoPi;
    if (!(theta < det::kTwoPi) || theta < 0) theta = 0;
  }

  double radius(const Vec2& q) const {
    const WedgePoint w = wedgeOf(q);
    return w.alpha + w.beta;
  }

 private:
  int n_;
  std::vector<Vec2> e_;
  std::vector<double> d_;  // cross2(e_j, e_{j+1}), the wedge's determinant
  bool positiveWedges_ = false;
};

double polygonArea(const std::vector<Vec2>& poly) {
  double a = 0;
  for (size_t i = 0, m = poly.size(); i < m; ++i) a += cross2(poly[i], poly[(i + 1) % m]);
  return 0.5 * a;
}

Vec3 meanOf(const std::vector<Vec3>& pts) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : pts) c += p;
  return pts.empty() ? c : Vec3(c / double(pts.size()));
}

// --- the section metric ---

bool collapsed(const Ring& ring) {
  if (ring.pole) return true;
  for (const Vec3& p : ring.points)
    if (p != ring.points[0]) return false;
  return true;
}

// Least-squares affine fit ring_j ≈ c + A·e_j in the ring's plane (normal = its vector area, basis from its
// first point); identity when the ring has no plane (a card) or A is (nearly) singular.
Eigen::Matrix2d sectionMetric(const RingSet& rings, double section, const NGon& g) {
  const Eigen::Matrix2d identity = Eigen::Matrix2d::Identity();
  const int k = patternRingIndex(rings, section);
  if (k < 0) return identity;
  const std::vector<Vec3>& p = rings.rings[size_t(k)].points;
  if (int(p.size()) != g.n() || g.n() < 3) return identity;
  const Vec3 area = loopVectorArea(p);
  if (!(area.norm() > 0)) return identity;
  const Vec3 normal = area.normalized();
  const Vec3 c = meanOf(p);
  Vec3 b1 = Vec3::Zero();
  for (const Vec3& q : p) {
    b1 = (q - c) - (q - c).dot(normal) * normal;
    if (b1.norm() > 0) break;
  }
  if (!(b1.norm() > 0)) return identity;
  b1.normalize();
  const Vec3 b2 = normal.cross(b1);

  const int n = g.n();
  std::vector<Vec2> x(static_cast<size_t>(n));
  Vec2 xMean = Vec2::Zero(), eMean = Vec2::Zero();
  for (int j = 0; j < n; ++j) {
    x[size_t(j)] = Vec2((p[size_t(j)] - c).dot(b1), (p[size_t(j)] - c).dot(b2));
    xMean += x[size_t(j)];
    eMean += g.vertex(j);
  }
  xMean /= double(n);
  eMean /= double(n);
  Eigen::Matrix2d sxe = Eigen::Matrix2d::Zero(), see = Eigen::Matrix2d::Zero();
  for (int j = 0; j < n; ++j) {
    const Vec2 dx = x[size_t(j)] - xMean, de = g.vertex(j) - eMean;
    sxe += dx * de.transpose();
    see += de * de.transpose();
  }
  const double seeDet = see(0, 0) * see(1, 1) - see(0, 1) * see(1, 0);
  if (!(std::fabs(seeDet) > 0)) return identity;
  Eigen::Matrix2d seeInv;
  seeInv << see(1, 1), -see(0, 1), -see(1, 0), see(0, 0);
  seeInv /= seeDet;
  const Eigen::Matrix2d A = sxe * seeInv;
  const double detA = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  if (!A.allFinite() || !(std::fabs(detA) > 1e-6 * A.squaredNorm())) return identity;
  return A;
}

// --- sites ---

// The disc angle of a direction d ≠ 0 inside wedge j, by bisection on det::sincos (no libm arctangent).
double angleInWedge(const Vec2& d, int j, int n) {
  double lo = det::kTwoPi * double(j) / double(n), hi = det::kTwoPi * double(j + 1) / double(n);
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    double s, c;
    det::sincos(mid, s, c);
    if (cross2(Vec2(c, s), d) > 0) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// A user site (x, y) = (r cos φ, r sin φ) of the unit disc (clamped to it) -> patternPoint(r, φ).
Vec2 userSiteToPattern(const Vec2& xy, const NGon& g) {
  if (!xy.allFinite()) return Vec2::Zero();
  const double r = std::min(1.0, xy.norm());
  if (!(r > 0)) return Vec2::Zero();
  const double phi = angleInWedge(xy, g.wedgeOf(xy).j, g.n());
  return g.point(r, phi);
}

// Uniform in the n-gon: rejection from its bounding square (acceptance ≥ 1/2).
Vec2 uniformInNGon(Rng& rng, const NGon& g) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    // Two statements: the order of evaluation of function arguments differs between g++ and clang (emcc).
    const double x = rng.uniform(-1.0, 1.0);
    const double y = rng.uniform(-1.0, 1.0);
    const Vec2 q(x, y);
    if (g.radius(q) <= 1) return q;
  }
  return Vec2::Zero();  // unreachable in practice (2⁻¹⁰⁰⁰)
}

// K sites by best-candidate sampling: each new site is the candidate farthest (under the metric) from the
// sites so far, so the pattern is even without being regular.
std::vector<Vec2> randomSites(int K, const NGon& g, const Eigen::Matrix2d& A, uint64_t seed, int tubeId) {
  Rng rng(mixSeed(seed ^ kSiteStream, uint64_t(int64_t(tubeId))));
  std::vector<Vec2> sites;
  sites.reserve(size_t(K));
  for (int i = 0; i < K; ++i) {
    Vec2 best = Vec2::Zero();
    double bestDist = -1;
    for (int c = 0; c < kSiteCandidates; ++c) {
      const Vec2 q = uniformInNGon(rng, g);
      double d = HUGE_VAL;
      for (const Vec2& s : sites) d = std::min(d, (A * (q - s)).squaredNorm());
      if (d > bestDist) {
        bestDist = d;
        best = q;
      }
    }
    sites.push_back(best);
  }
  return sites;
}

// --- cells ---

// The part of a convex polygon where w·(x − m) ≤ 0 (Sutherland–Hodgman against one half-plane).
std::vector<Vec2> clipHalfPlane(const std::vector<Vec2>& poly, const Vec2& w, const Vec2& m) {
  std::vector<Vec2> out;
  const size_t count = poly.size();
  out.reserve(count + 1);
  for (size_t i = 0; i < count; ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % count];
    const double ga = w.dot(a - m), gb = w.dot(b - m);
    if (ga <= 0) out.push_back(a);
    if ((ga < 0 && gb > 0) || (ga > 0 && gb < 0)) out.push_back(a + (ga / (ga - gb)) * (b - a));
  }
  // Drop repeated vertices (a vertex on or next to the line is kept once): they would become doubled hairs.
  std::vector<Vec2> clean;
  clean.reserve(out.size());
  for (const Vec2& p : out)
    if (clean.empty() || (p - clean.back()).norm() > kSameVertex) clean.push_back(p);
  while (clean.size() > 1 && (clean.back() - clean.front()).norm() <= kSameVertex) clean.pop_back();
  if (clean.size() < 3 || !(polygonArea(clean) > 0)) clean.clear();
  return clean;
}

// Voronoi cell of every site in the n-gon under |A·x|. Of coincident sites (closer than 1e-12 of the pattern
// radius under the metric) only the first keeps a cell; the later ones get an empty polygon.
std::vector<std::vector<Vec2>> voronoiCells(const std::vector<Vec2>& sites, const NGon& g,
                                           const Eigen::Matrix2d& A) {
  const Eigen::Matrix2d M = A.transpose() * A;
  const double coincident = 1e-24 * A.squaredNorm();
  const size_t K = sites.size();
  std::vector<std::vector<Vec2>> cells(K);
  for (size_t i = 0; i < K; ++i) {
    std::vector<Vec2> cell = g.vertices();
    for (size_t j = 0; j < K && !cell.empty(); ++j) {
      if (j == i) continue;
      const Vec2 diff = sites[j] - sites[i];
      if ((A * diff).squaredNorm() <= coincident) {
        if (j < i) cell.clear();  // the earlier of two coincident sites owns the cell
        continue;
      }
      // |A(x − s_i)|² ≤ |A(x − s_j)|²  ⟺  (s_j − s_i)ᵀ M (x − (s_i + s_j)/2) ≤ 0.
      cell = clipHalfPlane(cell, M * diff, 0.5 * (sites[i] + sites[j]));
    }
    cells[i] = std::move(cell);
  }
  return cells;
}

// --- cells on rings ---

// The polygon with a vertex added wherever an edge crosses a wedge ray (or passes through the origin), so
// every edge lies in one wedge, where the map to a ring is affine.
std::vector<Vec2> splitAtWedgeRays(const std::vector<Vec2>& polygon, const NGon& g) {
  std::vector<Vec2> out;
  std::vector<double> cuts;
  const size_t m = polygon.size();
  for (size_t i = 0; i < m; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % m];
    const Vec2 d = b - a;
    const double dLen = d.norm();
    out.push_back(a);
    cuts.clear();
    for (const Vec2& e : g.vertices()) {
      const double den = cross2(e, d);
      if (den == 0) continue;  // parallel to the ray
      const double t = -cross2(e, a) / den;
      // Crossings at a corner are the corner itself (either wedge maps it the same).
      if (t * dLen > kSameVertex && (1 - t) * dLen > kSameVertex && e.dot(a + t * d) > 0) cuts.push_back(t);
    }
    if (cross2(a, b) == 0 && a.dot(b) < 0) cuts.push_back(-a.dot(d) / d.dot(d));  // through the origin
    std::sort(cuts.begin(), cuts.end());
    double last = 0;  // rays meeting at one point of the edge (the origin) cut it once
    for (double t : cuts) {
      if ((t - last) * dLen > kSameVertex) out.push_back(a + t * d);
      last = t;
    }
  }
  return out;
}

// The §7 map of a wedge point onto a ring: c + α(o_j − c) + β(o_{j+1} − c).
Vec3 mapToRing(const WedgePoint& w, const Ring& ring, int n) {
  const Vec3& c = ring.centroid;
  const Vec3& o0 = ring.points[size_t(w.j)];
  const Vec3& o1 = ring.points[size_t((w.j + 1) % n)];
  return c + w.alpha * (o0 - c) + w.beta * (o1 - c);
}

std::vector<Vec3> mapWedgePoints(const std::vector<WedgePoint>& wedge, const Ring& ring, int n) {
  std::vector<Vec3> out(wedge.size());
  for (size_t i = 0; i < wedge.size(); ++i) out[i] = mapToRing(wedge[i], ring, n);
  return out;
}

std::vector<WedgePoint> wedgePoints(const std::vector<Vec2>& pts, const NGon& g) {
  std::vector<WedgePoint> out(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) out[i] = g.wedgeOf(pts[i]);
  return out;
}

// --- sub-ring samples ---
//
// A sub-ring's n points are chosen once per cell, as pattern points on the cell's boundary, and every ring gets
// their images. So sample j is the same parent (r, θ) on every ring: a sub-tube's outer strand is exactly the
// parent's §7 curve at that coordinate (it never slides along the cell edge from ring to ring, and rootPattern
// holds on every ring), and every sample lies exactly on the cell's image.
// The samples are uniform in arc length averaged over the rings, from the cell's first vertex, except that a
// sample moves onto a clearly reflex corner of the image near it (where the cell edge crosses a wedge ray and
// bends inward): a chord across such a corner would cut outside the cell, taking hair with it. (Measured on
// flattened tubes: aspect 0.7 becomes exact, 0.45 leaks 2–4× less.) Samples are not clustered on every kink:
// their mean is the centre buildStrands blends inner strands toward, and near the origin many rays meet.

// The images of the split vertices on every ring: images[k][i].
std::vector<std::vector<Vec3>> imagesOnRings(const std::vector<WedgePoint>& wedge, const RingSet& rings, int n) {
  std::vector<std::vector<Vec3>> out;
  out.reserve(rings.rings.size());
  for (const Ring& ring : rings.rings) out.push_back(mapWedgePoints(wedge, ring, n));
  return out;
}

// Length of split edge i → i+1 averaged over the rings (pattern length when every image is collapsed).
std::vector<double> meanEdgeLengths(const std::vector<Vec2>& split, const std::vector<std::vector<Vec3>>& images) {
  const size_t m = split.size();
  std::vector<double> len(m, 0.0);
  double total = 0;
  for (size_t i = 0; i < m; ++i) {
    for (const std::vector<Vec3>& img : images) len[i] += (img[(i + 1) % m] - img[i]).norm();
    len[i] /= double(std::max<size_t>(1, images.size()));
    total += len[i];
  }
  if (!(total > 0))
    for (size_t i = 0; i < m; ++i) len[i] = (split[(i + 1) % m] - split[i]).norm();
  return len;
}

// How sharply the cell's image turns clockwise (reflex: the cell is counter-clockwise) at split vertex v: the
// sine of the turn about each ring's normal, averaged over the rings (convex turns and collapsed rings count 0).
double reflexSine(size_t v, const std::vector<std::vector<Vec3>>& images, const std::vector<Vec3>& normals) {
  double sum = 0;
  for (size_t k = 0; k < images.size(); ++k) {
    const std::vector<Vec3>& img = images[k];
    const size_t m = img.size();
    const Vec3 a = img[v] - img[(v + m - 1) % m], b = img[(v + 1) % m] - img[v];
    const double len = a.norm() * b.norm();
    const double turn = len > 0 ? a.cross(b).dot(normals[k]) / len : 0.0;
    if (turn < 0) sum -= turn;
  }
  return images.empty() ? 0.0 : sum / double(images.size());
}

// Arc-length stations of the n samples (`at`: position of each split vertex, at[m] the total): uniform, then
// each moved onto the most reflex corner nearest to it, strongest corners first, while it keeps a quarter of
// a spacing from its neighbours (no doubled hairs). Station 0 stays at vertex 0, the start every ring shares.
std::vector<double> sampleStations(const std::vector<double>& at, const std::vector<double>& reflex, int n) {
  const size_t m = at.size() - 1;
  const double total = at[m], spacing = total / double(n);
  std::vector<double> station(size_t(n) + 1);
  for (int j = 0; j <= n; ++j) station[size_t(j)] = total * double(j) / double(n);
  if (!(total > 0)) return station;
  std::vector<size_t> corner(size_t(n), 0);  // per station, its candidate split vertex (0 = none)
  for (size_t v = 1; v < m; ++v) {
    const int j = int(std::floor(at[v] / spacing + 0.5));
    if (j <= 0 || j >= n || !(reflex[v] >= kMinReflexSine)) continue;
    if (corner[size_t(j)] == 0 || reflex[v] > reflex[corner[size_t(j)]]) corner[size_t(j)] = v;
  }
  std::vector<int> order;
  for (int j = 1; j < n; ++j)
    if (corner[size_t(j)] != 0) order.push_back(j);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return reflex[corner[size_t(a)]] > reflex[corner[size_t(b)]]; });
  for (int j : order) {
    const double s = at[corner[size_t(j)]];
    if (s - station[size_t(j) - 1] >= 0.25 * spacing && station[size_t(j) + 1] - s >= 0.25 * spacing)
      station[size_t(j)] = s;
  }
  return station;
}

// The n pattern points of a cell's sub-rings, the first at the cell's first vertex, counter-clockwise. Within
// a split edge the images are affine in the pattern point, so arc-length fractions carry over exactly.
std::vector<Vec2> subRingPattern(const std::vector<Vec2>& split, const std::vector<std::vector<Vec3>>& images,
                                 const std::vector<Vec3>& normals, int n) {
  const size_t m = split.size();
  const std::vector<double> len = meanEdgeLengths(split, images);
  std::vector<double> at(m + 1, 0.0), reflex(m, 0.0);
  for (size_t i = 0; i < m; ++i) {
    at[i + 1] = at[i] + len[i];
    reflex[i] = reflexSine(i, images, normals);
  }
  const std::vector<double> station = sampleStations(at, reflex, n);
  std::vector<Vec2> out(size_t(n), split[0]);
  size_t i = 0;
  for (int j = 1; j < n; ++j) {
    const double s = station[size_t(j)];
    while (i + 1 < m && at[i + 1] <= s) ++i;
    const double u = len[i] > 0 ? std::min(1.0, std::max(0.0, (s - at[i]) / len[i])) : 0.0;
    out[size_t(j)] = u == 0 ? split[i] : Vec2((1 - u) * split[i] + u * split[(i + 1) % m]);
  }
  return out;
}

// Arc-length fraction of each ring centroid along the parent's medial axis (uniform when it has no length).
std::vector<double> axisFractions(const RingSet& rings) {
  const size_t N = rings.rings.size();
  std::vector<double> t(N, 0.0);
  for (size_t k = 1; k < N; ++k)
    t[k] = t[k - 1] + (rings.rings[k].centroid - rings.rings[k - 1].centroid).norm();
  const double total = N ? t[N - 1] : 0.0;
  for (size_t k = 0; k < N; ++k) t[k] = total > 0 ? t[k] / total : (N > 1 ? double(k) / double(N - 1) : 0.0);
  return t;
}

// Separation and taper: a sub-ring's scale about its centroid at axis fraction t (never negative).
double subRingScale(const FractureParams& params, double t) {
  const double sep = std::isfinite(params.separation) ? params.separation : 0.0;
  const double taper = std::isfinite(params.taper) ? params.taper : 0.0;
  return std::max(0.0, (1 - sep * t) * (1 - taper * t * t));
}

bool consistentRings(const RingSet& rings, int n) {
  if (rings.rings.empty() || n < 3) return false;
  for (const Ring& ring : rings.rings)
    if (int(ring.points.size()) != n) return false;
  return true;
}

// --- hair shares ---

// hairs split over the sub-tubes by pattern area: largest remainder (ties by order), then every sub-tube
// left without hair takes one from the biggest share while the hairs allow it.
std::vector<int> hairShares(const std::vector<SubTube>& subs, int hairs) {
  std::vector<int> share(subs.size(), 0);
  double total = 0;
  for (const SubTube& s : subs) total += s.patternArea;
  if (subs.empty() || hairs <= 0 || !(total > 0)) return share;
  std::vector<double> remainder(subs.size());
  int given = 0;
  for (size_t i = 0; i < subs.size(); ++i) {
    const double quota = double(hairs) * subs[i].patternArea / total;
    share[i] = std::min(hairs, int(std::floor(quota)));
    remainder[i] = quota - std::floor(quota);
    given += share[i];
  }
  std::vector<size_t> order(subs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return remainder[a] > remainder[b]; });
  for (size_t i = 0; given < hairs; i = (i + 1) % order.size(), ++given) ++share[order[i]];
  for (size_t i = 0; i < share.size() && hairs >= int(share.size()); ++i) {
    if (share[i] > 0) continue;
    const size_t donor = size_t(std::max_element(share.begin(), share.end()) - share.begin());
    --share[donor];
    ++share[i];
  }
  return share;
}

// The parent's medial axis per point, exactly as buildStrands computes it for the unsmoothed tube.
void parentAxis(const RingSet& rings, int upsample, std::vector<float>& axis, std::vector<float>& axisRadius) {
  const size_t N = rings.rings.size();
  std::vector<Vec3> centroid(N);
  std::vector<double> radius(N);
  for (size_t k = 0; k < N; ++k) {
    const std::vector<Vec3>& p = rings.rings[k].points;
    const int n = int(p.size());
    Vec3 c = Vec3::Zero();
    for (int j = 0; j < n; ++j) c += p[size_t(j)];
    centroid[k] = c / double(n);
    double sum = 0;
    for (int j = 0; j < n; ++j) sum += (p[size_t(j)] - centroid[k]).norm();
    radius[k] = sum / n;
  }
  upsampleMedialAxis(centroid, radius, upsample, axis, axisRadius);
}

// The parent pattern point of strand s of a sub-tube holding `share` strands: its outer strand j sits at the
// ring-0 sample rootPattern[j]; an inner one at (r', θ') at the same blend toward the samples' mean as its
// position (qc + r'·(R(θ') − qc)).
Vec2 subStrandPattern(const SubTube& sub, int s, int share, const std::vector<std::pair<double, double>>& inner,
                      const Vec2& qc) {
  const std::vector<Vec2>& rp = sub.rootPattern;
  const int n = int(rp.size());
  const int outerCount = std::min(share, n);
  if (s < outerCount) return rp[size_t((int64_t(s) * n) / outerCount)];
  const double r = inner[size_t(s - outerCount)].first, theta = inner[size_t(s - outerCount)].second;
  const auto [j0, j1, f] = ringPosition(theta, n);
  return qc + r * (((1 - f) * rp[size_t(j0)] + f * rp[size_t(j1)]) - qc);
}

// innerRootAttribute with the outer strands' mean computed once per tube (the same sums, so the same values).
class ParentAttributes {
 public:
  explicit ParentAttributes(const std::vector<RootAttribute>& outer) : outer_(outer) {
    mean_.uv.setZero();
    mean_.color.setZero();
    for (const RootAttribute& o : outer) {
      mean_.uv += o.uv;
      mean_.color += o.color;
    }
    if (!outer.empty()) {
      mean_.uv /= double(outer.size());
      mean_.color /= double(outer.size());
    }
  }
  RootAttribute at(double r, double theta) const {
    RootAttribute a;
    const int n = int(outer_.size());
    if (n == 0) return a;
    const auto [j0, j1, f] = ringPosition(theta, n);
    a.uv = mean_.uv + r * (((1 - f) * outer_[size_t(j0)].uv + f * outer_[size_t(j1)].uv) - mean_.uv);
    a.color = mean_.color + r * (((1 - f) * outer_[size_t(j0)].color + f * outer_[size_t(j1)].color) - mean_.color);
    return a;
  }

 private:
  const std::vector<RootAttribute>& outer_;
  RootAttribute mean_;
};

// Whether the tube is fractured at all (else it is grown whole by buildStrandsInto).
bool fractures(const RingSet& rings, const StrandParams& sp, const FractureParams& params, int tubeId) {
  const int n = rings.rings.empty() ? 0 : int(rings.rings[0].points.size());
  // A ring tube (periodic) is not fractured yet: its sub-tubes would need closed rings too.
  return params.enabled && cellCountFor(params, tubeId) > 1 && consistentRings(rings, n) && sp.hairsPerTube > 0 &&
         !rings.periodic;
}

// The strands of a tube that fractures (`fractures`), grown in its sub-tubes `subs`.
void buildFracturedImpl(StrandSet& out, const PolyMesh& mesh, const RingSet& rings, const StrandParams& sp,
                        int tubeId, const std::vector<SubTube>& subs) {
  if (subs.size() < 2) {  // every site coincident: one cell, the tube itself
    buildStrandsInto(out, mesh, rings, sp, tubeId);
    return;
  }
  const int n = int(rings.rings[0].points.size());
  const std::vector<int> share = hairShares(subs, sp.hairsPerTube);
  const NGon g(n);
  const int N = int(rings.rings.size());
  const int P = (N - 1) * std::max(1, sp.upsample) + 1;
  const std::vector<RootAttribute> parentAttr = outerRootAttributes(mesh, rings.rings[0]);

  resizeStrandSet(out, sp.hairsPerTube, P, sp.perPointWidth);
  // The cells' strands come from patterns of their own: the whole tube's is made again if fracture goes off, and
  // not held meanwhile (16 bytes an inner strand, at the fractured groom's peak memory).
  out.pattern = SunflowerPattern{};
  parentAxis(rings, sp.upsample, out.axis, out.axisRadius);
  // Every cell's strands are written in place (buildStrandSlice), blend arrays included; when a cell's strands
  // are not blends the tube is described by its points (no blend at all).
  StrandBlend& blend = out.blend;
  blend.r.resize(size_t(sp.hairsPerTube));
  blend.theta.resize(size_t(sp.hairsPerTube));
  blend.source.resize(size_t(sp.hairsPerTube));
  blend.piece.resize(size_t(sp.hairsPerTube));
  const ParentAttributes attr(parentAttr);
  size_t base = 0;  // first strand of the current sub-tube in `out`
  for (size_t c = 0; c < subs.size(); ++c) {
    if (share[c] <= 0) continue;
    StrandParams csp = sp;
    csp.hairsPerTube = share[c];
    csp.project = false;  // sub-tube walls are not on the mesh
    csp.seed = mixSeed(sp.seed ^ kCellHairStream, uint64_t(subs[c].cell));
    const int innerCount = share[c] - std::min(share[c], n);
    const std::vector<std::pair<double, double>> inner =
        innerCoordinates(innerCount, csp.density, csp.jitter, csp.seed, tubeId);
    StrandSlice slice;
    slice.base = base;
    slice.inner = &inner;
    StrandBlend::Piece piece;
    slice.piece = &piece;
    if (!buildStrandSlice(out, mesh, subs[c].rings, csp, tubeId, slice)) {  // cannot happen with consistent rings
      out = StrandSet{};
      return;
    }
    const size_t S = size_t(share[c]);
    // The strands are blends in their sub-tube: its blend is a piece of the tube's (expansion.h).
    if (!blend.source.empty()) {
      if (slice.described) {
        const uint32_t index = uint32_t(blend.pieces.size());
        blend.pieces.push_back(std::move(piece));
        std::fill(blend.piece.begin() + ptrdiff_t(base), blend.piece.begin() + ptrdiff_t(base + S), index);
      } else {
        blend = StrandBlend{};
      }
    }

    Vec2 qc = Vec2::Zero();
    for (const Vec2& q : subs[c].rootPattern) qc += q;
    qc /= double(subs[c].rootPattern.size());
    for (size_t s = 0; s < S; ++s) {
      const size_t o = base + s;
      double r, theta;
      g.coordinates(subStrandPattern(subs[c], int(s), share[c], inner, qc), r, theta);
      r = std::min(1.0, r);
      out.r[o] = float(r);
      out.theta[o] = thetaToFloat(theta);
      out.flags[o] |= kStrandSubTube;
      out.clump[o] = uint32_t(subs[c].cell);
      const RootAttribute a = attr.at(r, theta);
      out.rootUV[o * 2] = float(a.uv.x());
      out.rootUV[o * 2 + 1] = float(a.uv.y());
      for (int d = 0; d < 3; ++d) out.color[o * 3 + size_t(d)] = float(a.color[d]);
    }
    base += S;
  }
}

}  // namespace

int patternRingIndex(const RingSet& rings, double section) {
  const int N = int(rings.rings.size());
  if (N == 0) return -1;
  const double s = std::isfinite(section) ? std::min(1.0, std::max(0.0, section)) : 0.0;
  const int k = std::min(N - 1, int(std::floor(s * (N - 1) + 0.5)));
  for (int d = 0; d < N; ++d)
    for (int kk : {k - d, k + d})  // rootward first on a tie
      if (kk >= 0 && kk < N && !collapsed(rings.rings[size_t(kk)])) return kk;
  return -1;
}

int cellCountFor(const FractureParams& params, int tubeId) {
  int K = params.cells;
  if (!params.sites.empty()) {
    K = int(std::min(params.sites.size(), size_t(kMaxCells)));
  } else {
    const auto it = std::lower_bound(params.tubeCells.begin(), params.tubeCells.end(), tubeId,
                                     [](const std::pair<int, int>& e, int id) { return e.first < id; });
    if (it != params.tubeCells.end() && it->first == tubeId) K = it->second;
  }
  return std::min(kMaxCells, std::max(1, K));
}

Vec2 patternPoint(double r, double theta, int n) { return NGon(n).point(r, theta); }

void patternCoordinates(const Vec2& q, int n, double& r, double& theta) { NGon(n).coordinates(q, r, theta); }

int CellPattern::cellOf(const Vec2& q) const {
  int best = 0;
  double bestDist = HUGE_VAL;
  for (size_t i = 0; i < sites.size(); ++i) {
    if (i < cells.size() && cells[i].empty()) continue;  // a coincident site's empty cell never owns a point
    const double d = (metric * (q - sites[i])).squaredNorm();
    if (d < bestDist) {
      bestDist = d;
      best = int(i);
    }
  }
  return best;
}

CellPattern makeCellPattern(const RingSet& rings, const FractureParams& params, int tubeId) {
  CellPattern out;
  out.n = rings.rings.empty() ? 0 : int(rings.rings[0].points.size());
  if (out.n < 3) return out;
  const NGon g(out.n);
  out.metric = sectionMetric(rings, params.section, g);
  const int K = cellCountFor(params, tubeId);
  if (!params.sites.empty()) {
    for (int i = 0; i < K; ++i) out.sites.push_back(userSiteToPattern(params.sites[size_t(i)], g));
  } else {
    out.sites = randomSites(K, g, out.metric, params.seed, tubeId);
  }
  out.cells = voronoiCells(out.sites, g, out.metric);
  return out;
}

std::vector<Vec3> mapPolygonToRing(const std::vector<Vec2>& polygon, const Ring& ring, int n,
                                   std::vector<Vec2>* pattern) {
  if (pattern) pattern->clear();
  if (n < 3 || int(ring.points.size()) != n || polygon.empty()) return {};
  const NGon g(n);
  std::vector<Vec2> split = splitAtWedgeRays(polygon, g);
  std::vector<Vec3> image = mapWedgePoints(wedgePoints(split, g), ring, n);
  if (pattern) *pattern = std::move(split);
  return image;
}

std::vector<std::vector<Vec3>> cellOutlinesOnSection(const RingSet& rings, const FractureParams& params, int tubeId) {
  std::vector<std::vector<Vec3>> out;
  const int k = patternRingIndex(rings, params.section);
  if (k < 0) return out;
  const CellPattern pattern = makeCellPattern(rings, params, tubeId);
  for (const auto& cell : pattern.cells) {
    if (cell.size() < 3) continue;
    out.push_back(mapPolygonToRing(cell, rings.rings[size_t(k)], pattern.n));
  }
  return out;
}

std::vector<SubTube> buildSubTubes(const RingSet& rings, const CellPattern& pattern,
                                   const FractureParams& params) {
  std::vector<SubTube> out;
  const int n = pattern.n;
  if (!consistentRings(rings, n)) return out;
  const NGon g(n);
  const std::vector<double> t = axisFractions(rings);
  std::vector<Vec3> normals;  // unit vector areas (zero for poles and cards: no reflex corners there)
  for (const Ring& ring : rings.rings) {
    const Vec3 a = loopVectorArea(ring.points);
    normals.push_back(a.norm() > 0 ? Vec3(a.normalized()) : Vec3::Zero());
  }
  for (size_t i = 0; i < pattern.cells.size(); ++i) {
    const std::vector<Vec2>& cell = pattern.cells[i];
    const double area = polygonArea(cell);
    if (cell.size() < 3 || !(area > 0)) continue;
    // The split polygon and the sample points do not depend on the ring: once per cell.
    const std::vector<Vec2> split = splitAtWedgeRays(cell, g);
    const std::vector<Vec2> samples =
        subRingPattern(split, imagesOnRings(wedgePoints(split, g), rings, n), normals, n);
    const std::vector<WedgePoint> wedge = wedgePoints(samples, g);
    SubTube sub;
    sub.cell = int(i);
    sub.patternArea = area;
    sub.rootPattern = samples;
    for (size_t k = 0; k < rings.rings.size(); ++k) {
      const Ring& parent = rings.rings[k];
      Ring ring;
      ring.value = parent.value;
      ring.flat = parent.flat;
      ring.pole = parent.pole;
      ring.points = mapWedgePoints(wedge, parent, n);
      const Vec3 c = meanOf(ring.points);
      const double scale = subRingScale(params, t[k]);
      for (Vec3& p : ring.points) p = c + scale * (p - c);
      ring.centroid = meanOf(ring.points);
      sub.rings.medialAxis.push_back(ring.centroid);
      sub.rings.rings.push_back(std::move(ring));
    }
    out.push_back(std::move(sub));
  }
  return out;
}

void buildFracturedStrandsInto(StrandSet& out, const PolyMesh& mesh, const RingSet& rings,
                               const StrandParams& strandParams, const FractureParams& params, int tubeId,
                               std::vector<SubTube>* subTubes) {
  if (subTubes) subTubes->clear();
  try {
    if (!fractures(rings, strandParams, params, tubeId)) {
      buildStrandsInto(out, mesh, rings, strandParams, tubeId);
      return;
    }
    std::vector<SubTube> subs = buildSubTubes(rings, makeCellPattern(rings, params, tubeId), params);
    buildFracturedImpl(out, mesh, rings, strandParams, tubeId, subs);
    if (subTubes && subs.size() >= 2 && out.strands > 0) *subTubes = std::move(subs);
  } catch (...) {  // only std::bad_alloc can get here: no strands, no throw
    out = StrandSet{};
    if (subTubes) subTubes->clear();
  }
}

void buildFracturedStrandsFrom(StrandSet& out, const PolyMesh& mesh, const RingSet& rings,
                               const StrandParams& strandParams, const FractureParams& params, int tubeId,
                               const std::vector<SubTube>& subTubes) {
  try {
    if (!fractures(rings, strandParams, params, tubeId)) buildStrandsInto(out, mesh, rings, strandParams, tubeId);
    else buildFracturedImpl(out, mesh, rings, strandParams, tubeId, subTubes);
  } catch (...) {  // only std::bad_alloc can get here: no strands, no throw
    out = StrandSet{};
  }
}

}  // namespace hairtubes
