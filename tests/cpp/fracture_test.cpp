// Voronoi fracture (docs/method.md §10, fracture.h): pattern space, cells, their images on rings, sub-tubes, strands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hairtubes/fracture.h"
#include "hairtubes/rng.h"
#include "hairtubes/strands.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

const double kPi = 3.14159265358979323846;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double area2(const std::vector<Vec2>& poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) a += cross2(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * a;
}

double ngonArea(int n) { return 0.5 * n * std::sin(2 * kPi / n); }

double angleDiff(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 2 * kPi);
  return std::min(d, 2 * kPi - d);
}

// Distance from q to the boundary of a polygon, and whether q is inside (crossing number).
double distanceToBoundary(const Vec2& q, const std::vector<Vec2>& poly) {
  double best = HUGE_VAL;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()], d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - q).norm());
  }
  return best;
}

bool strictlyInside(const Vec2& q, const std::vector<Vec2>& poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool insideWithin(const Vec2& q, const std::vector<Vec2>& poly, double tol) {
  return !poly.empty() && (strictlyInside(q, poly) || distanceToBoundary(q, poly) <= tol);
}

// A 3-D polygon and a point in the polygon's plane (normal = its vector area).
struct PlaneChart {
  Vec3 origin, u, v;
  explicit PlaneChart(const std::vector<Vec3>& poly) {
    origin = Vec3::Zero();
    for (const Vec3& p : poly) origin += p / double(poly.size());
    const Vec3 nrm = loopVectorArea(poly).normalized();
    u = (std::fabs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
    v = nrm.cross(u);
  }
  Vec2 operator()(const Vec3& p) const { return Vec2((p - origin).dot(u), (p - origin).dot(v)); }
  std::vector<Vec2> operator()(const std::vector<Vec3>& poly) const {
    std::vector<Vec2> out;
    for (const Vec3& p : poly) out.push_back((*this)(p));
    return out;
  }
};

// Hand-built circular rings on the z axis (no mesh), optionally a pole at the root.
RingSet circleRings(int N, int n, double radius, bool rootPole = false) {
  RingSet rs;
  for (int k = 0; k < N; ++k) {
    Ring ring;
    const double rad = (rootPole && k == 0) ? 0.0 : radius;
    for (int j = 0; j < n; ++j) {
      const double a = 2 * kPi * j / n;
      ring.points.emplace_back(rad * std::cos(a), rad * std::sin(a), 0.25 * k);
    }
    ring.centroid = Vec3(0, 0, 0.25 * k);
    ring.pole = rad == 0;
    rs.rings.push_back(ring);
    rs.medialAxis.push_back(ring.centroid);
  }
  return rs;
}

// Elliptic rings (semi-axes a along x, b along y) at parametric angles: the §7 map is then one affine map.
RingSet ellipseRings(int N, int n, double a, double b) {
  RingSet rs;
  for (int k = 0; k < N; ++k) {
    Ring ring;
    for (int j = 0; j < n; ++j) {
      const double t = 2 * kPi * j / n;
      ring.points.emplace_back(a * std::cos(t), b * std::sin(t), 0.3 * k);
    }
    ring.centroid = Vec3(0, 0, 0.3 * k);
    rs.rings.push_back(ring);
    rs.medialAxis.push_back(ring.centroid);
  }
  return rs;
}

// Real rings (buildRings) on a tubegen tube whose field is the ring fraction (as in rings_test): with
// flatten/bend/twist, the rings are elliptic, tilted and uniform in arc length (so the map is only
// piecewise affine).
struct TestTube {
  PolyMesh mesh;
  RingSet rings;
};

TestTube realTube(double flatten, double bend, double twist, int N = 12) {
  tubegen::TubeSpec s;
  s.around = 24;
  s.along = 48;
  s.length = 3.0;
  s.radius = 0.4;
  s.flatten = flatten;
  s.bend = bend;
  s.twist = twist;
  TestTube t;
  t.mesh = tubegen::makeTube(s);
  TubeField f;
  f.tubeClass = TubeClass::OpenBoth;
  f.values = Eigen::VectorXd::Constant(t.mesh.vertexCount(), 1.0);
  for (int k = 0; k < s.along; ++k)
    for (int i = 0; i < s.around; ++i) f.values[k * s.around + i] = double(k) / double(s.along - 1);
  for (int i = 0; i < s.around; ++i) {
    f.endLoop[0].push_back(uint32_t(i));
    f.endLoop[1].push_back(uint32_t((s.along - 1) * s.around + i));
  }
  RingParams p;
  p.isolines = N;
  Result<RingSet> r = buildRings(t.mesh, f, p);
  EXPECT_TRUE(r.ok()) << r.status.message;
  t.rings = std::move(r.value);
  return t;
}

// A tubegen cylinder's own vertex rings (the §7 map is then a similarity on every wedge).
TestTube cylinderTube(int N = 9) {
  TestTube t;
  tubegen::TubeSpec s;
  s.around = 16;
  s.along = N;
  s.length = 2.0;
  s.radius = 0.5;
  t.mesh = tubegen::makeTube(s);
  for (int k = 0; k < N; ++k) {
    Ring ring;
    for (int j = 0; j < s.around; ++j) ring.points.push_back(t.mesh.positions[size_t(k * s.around + j)]);
    for (const Vec3& p : ring.points) ring.centroid += p / double(s.around);
    ring.value = double(k) / (N - 1);
    t.rings.rings.push_back(ring);
    t.rings.medialAxis.push_back(ring.centroid);
  }
  return t;
}

FractureParams fracture(int cells, uint64_t seed = 7) {
  FractureParams p;
  p.enabled = true;
  p.cells = cells;
  p.seed = seed;
  return p;
}

Vec3 strandPoint(const StrandSet& s, int strand, int i) {
  const float* p = &s.positions[(size_t(strand) * s.pointsPerStrand + i) * 3];
  return Vec3(p[0], p[1], p[2]);
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool sameStrands(const StrandSet& a, const StrandSet& b) {
  return a.strands == b.strands && a.pointsPerStrand == b.pointsPerStrand && sameBytes(a.positions, b.positions) &&
         sameBytes(a.t, b.t) && sameBytes(a.width, b.width) && sameBytes(a.r, b.r) && sameBytes(a.theta, b.theta) &&
         sameBytes(a.flags, b.flags) && sameBytes(a.rootUV, b.rootUV) && sameBytes(a.color, b.color) &&
         sameBytes(a.clump, b.clump) && sameBytes(a.axis, b.axis) && sameBytes(a.axisRadius, b.axisRadius);
}

// Largest-remainder shares, computed independently of fracture.cpp.
std::vector<int> expectedShares(const std::vector<double>& areas, int hairs) {
  double total = 0;
  for (double a : areas) total += a;
  std::vector<int> share;
  std::vector<std::pair<double, int>> rem;
  int given = 0;
  for (size_t i = 0; i < areas.size(); ++i) {
    const double q = hairs * areas[i] / total;
    share.push_back(int(std::floor(q)));
    given += share.back();
    rem.emplace_back(-(q - std::floor(q)), int(i));
  }
  std::sort(rem.begin(), rem.end());
  for (int i = 0; given < hairs; ++i, ++given) ++share[size_t(rem[size_t(i)].second)];
  return share;
}

}  // namespace

// --- pattern space ---

TEST(FracturePattern, RoundTrip) {
  Rng rng(99);
  for (int n : {4, 7, 24}) {
    for (int i = 0; i < 2000; ++i) {
      const double r = i == 0 ? 1.0 : rng.uniform(1e-3, 1.0), theta = rng.uniform(0, 2 * kPi);
      const Vec2 q = patternPoint(r, theta, n);
      double r2, t2;
      patternCoordinates(q, n, r2, t2);
      EXPECT_NEAR(r2, r, 1e-12) << n;
      EXPECT_LT(angleDiff(t2, theta), 1e-12) << n << " " << theta;
      EXPECT_GE(t2, 0);
      EXPECT_LT(t2, 2 * kPi);
      // And back: pattern point -> coordinates -> the same point.
      EXPECT_LT((patternPoint(r2, t2, n) - q).norm(), 1e-12);
    }
    // The n-gon's vertices are the ring samples' images: patternPoint(1, 2πj/n) = e_j.
    for (int j = 0; j < n; ++j) {
      const Vec2 e = patternPoint(1, 2 * kPi * j / n, n);
      EXPECT_NEAR(e.x(), std::cos(2 * kPi * j / n), 1e-14);
      EXPECT_NEAR(e.y(), std::sin(2 * kPi * j / n), 1e-14);
    }
    // Straight edges between vertices: half way along wedge 0 is the edge midpoint.
    EXPECT_LT((patternPoint(1, kPi / n, n) - 0.5 * (patternPoint(1, 0, n) + patternPoint(1, 2 * kPi / n, n))).norm(),
              1e-14);
    double r0, t0;
    patternCoordinates(Vec2::Zero(), n, r0, t0);
    EXPECT_EQ(r0, 0);
    EXPECT_EQ(t0, 0);
  }
}

TEST(FracturePattern, CellCount) {
  FractureParams p;
  p.cells = 5;
  EXPECT_EQ(cellCountFor(p, 3), 5);
  p.tubeCells = {{1, 3}, {4, 9}, {7, 0}};
  EXPECT_EQ(cellCountFor(p, 1), 3);
  EXPECT_EQ(cellCountFor(p, 4), 9);
  EXPECT_EQ(cellCountFor(p, 7), 1);  // at least one
  EXPECT_EQ(cellCountFor(p, 5), 5);
  p.cells = 100000;
  EXPECT_EQ(cellCountFor(p, 5), 256);  // at most 256
  p.sites = {Vec2(0.1, 0), Vec2(-0.5, 0.2)};
  EXPECT_EQ(cellCountFor(p, 4), 2);  // user sites decide K
}

// --- cells ---

TEST(FractureCells, PartitionTheNGon) {
  for (int n : {4, 7, 24}) {
    for (int K : {1, 2, 5, 17, 60}) {
      const RingSet rs = n == 24 ? ellipseRings(3, n, 1.5, 0.6) : circleRings(3, n, 1.0);
      const CellPattern cp = makeCellPattern(rs, fracture(K, uint64_t(K)), 3);
      ASSERT_EQ(cp.n, n);
      ASSERT_EQ(int(cp.sites.size()), K);
      ASSERT_EQ(int(cp.cells.size()), K);
      double sum = 0;
      for (int i = 0; i < K; ++i) {
        const std::vector<Vec2>& c = cp.cells[size_t(i)];
        ASSERT_GE(c.size(), 3u) << n << " " << K << " " << i;
        sum += area2(c);
        for (size_t v = 0; v < c.size(); ++v) {  // convex and counter-clockwise: every turn is a left turn
          const Vec2 a = c[v], b = c[(v + 1) % c.size()], d = c[(v + 2) % c.size()];
          EXPECT_GE(cross2(b - a, d - b), -1e-12);
        }
        EXPECT_TRUE(insideWithin(cp.sites[size_t(i)], c, 1e-12));
        EXPECT_EQ(cp.cellOf(cp.sites[size_t(i)]), i);
      }
      EXPECT_NEAR(sum, ngonArea(n), 1e-9 * ngonArea(n)) << n << " " << K;
      // cellOf (nearest site under the metric) agrees with point-in-polygon away from cell edges.
      Rng rng(5);
      int checked = 0;
      for (int t = 0; t < 3000; ++t) {
        const Vec2 q = patternPoint(std::sqrt(rng.uniform()), rng.uniform(0, 2 * kPi), n);
        const int owner = cp.cellOf(q);
        const std::vector<Vec2>& c = cp.cells[size_t(owner)];
        if (distanceToBoundary(q, c) < 1e-9) continue;
        ++checked;
        EXPECT_TRUE(strictlyInside(q, c)) << n << " " << K;
        for (int i = 0; i < K; ++i) {
          if (i != owner && distanceToBoundary(q, cp.cells[size_t(i)]) > 1e-9) {
            EXPECT_FALSE(strictlyInside(q, cp.cells[size_t(i)]));
          }
        }
      }
      EXPECT_GT(checked, 2900);
    }
  }
}

TEST(FractureCells, UserSitesHonoured) {
  const RingSet rs = circleRings(4, 24, 0.8);
  FractureParams p = fracture(5);
  p.sites = {Vec2(0.5, 0.1), Vec2(-0.4, 0.4), Vec2(0.0, -0.6), Vec2(0.05, 0.0), Vec2(3.0, 4.0)};  // last: outside
  const CellPattern cp = makeCellPattern(rs, p, 0);
  ASSERT_EQ(cp.sites.size(), 5u);
  for (size_t i = 0; i < p.sites.size(); ++i) {
    const Vec2 xy = p.sites[i];
    const double r = std::min(1.0, xy.norm());
    double phi = std::atan2(xy.y(), xy.x());
    if (phi < 0) phi += 2 * kPi;
    EXPECT_LT((cp.sites[i] - patternPoint(r, phi, 24)).norm(), 1e-12) << i;
    EXPECT_EQ(cp.cellOf(cp.sites[i]), int(i));
    EXPECT_TRUE(insideWithin(cp.sites[i], cp.cells[i], 1e-12));
  }
  double r4, t4;  // the clamped site lies on the boundary at its angle
  patternCoordinates(cp.sites[4], 24, r4, t4);
  EXPECT_NEAR(r4, 1.0, 1e-12);
  EXPECT_NEAR(t4, std::atan2(4.0, 3.0), 1e-12);
}

TEST(FractureCells, CoincidentSitesGetEmptyCells) {
  const TestTube t = cylinderTube();
  FractureParams p = fracture(4);
  p.sites = {Vec2(0.5, 0), Vec2(-0.5, 0), Vec2(0.5, 0), Vec2(0, 0.5)};
  const CellPattern cp = makeCellPattern(t.rings, p, 0);
  ASSERT_EQ(cp.cells.size(), 4u);
  EXPECT_TRUE(cp.cells[2].empty());  // the later of the coincident pair
  EXPECT_FALSE(cp.cells[0].empty());
  EXPECT_EQ(cp.cellOf(cp.sites[2]), 0);
  double sum = 0;
  for (const auto& c : cp.cells) sum += area2(c);
  EXPECT_NEAR(sum, ngonArea(16), 1e-9);
  StrandParams sp;
  sp.hairsPerTube = 300;
  std::vector<SubTube> subs;
  StrandSet s;
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 0, &subs);
  ASSERT_EQ(subs.size(), 3u);  // no sub-tube for the empty cell
  EXPECT_EQ(subs[0].cell, 0);
  EXPECT_EQ(subs[1].cell, 1);
  EXPECT_EQ(subs[2].cell, 3);
  EXPECT_EQ(s.strands, 300);
  for (int i = 0; i < s.strands; ++i) EXPECT_NE(s.clump[size_t(i)], 2u);
  // All sites coincident: one cell, i.e. the plain tube.
  p.sites = {Vec2(0.2, 0.2), Vec2(0.2, 0.2)};
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 0, &subs);
  EXPECT_TRUE(sameStrands(s, buildStrands(t.mesh, t.rings, sp, 0)));
}

// --- the section metric ---

TEST(FractureMetric, CircleIsAScaledRotation) {
  const CellPattern cp = makeCellPattern(circleRings(4, 24, 0.7), fracture(6), 1);
  const Eigen::Matrix2d M = cp.metric.transpose() * cp.metric;
  EXPECT_NEAR(M(0, 0), 0.49, 1e-12);
  EXPECT_NEAR(M(1, 1), 0.49, 1e-12);
  EXPECT_NEAR(M(0, 1), 0.0, 1e-12);
  // A real (tubegen) round tube too, uniform in arc length.
  const TestTube t = realTube(1.0, 0.8, 0.0);
  const Eigen::Matrix2d M2 = makeCellPattern(t.rings, fracture(6), 1).metric.transpose() *
                             makeCellPattern(t.rings, fracture(6), 1).metric;
  EXPECT_NEAR(M2(0, 0) / M2(1, 1), 1.0, 1e-3);
  EXPECT_NEAR(M2(0, 1) / M2(1, 1), 0.0, 1e-3);
}

TEST(FractureMetric, EllipseStretchesTheCells) {
  const RingSet rs = ellipseRings(4, 24, 2.0, 0.5);
  FractureParams p = fracture(2);
  p.sites = {Vec2(-0.2, -0.2), Vec2(0.2, 0.2)};
  const CellPattern cp = makeCellPattern(rs, p, 0);
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(cp.metric);
  EXPECT_NEAR(svd.singularValues()[0], 2.0, 1e-12);
  EXPECT_NEAR(svd.singularValues()[1], 0.5, 1e-12);
  // Known bisector: with metric diag(4, 0.25) it is 4x + 0.25y = 0 (identity: x + y = 0).
  const Vec2 q(0.02, -0.2);  // x + y < 0 but 4x + 0.25y > 0
  EXPECT_EQ(cp.cellOf(q), 1);
  EXPECT_EQ(makeCellPattern(circleRings(4, 24, 1.0), p, 0).cellOf(q), 0);
  for (const Vec2& v : cp.cells[0]) EXPECT_LE(4 * v.x() + 0.25 * v.y(), 1e-12);
  // Many cells: they look round on the ring, so in pattern space they are 4× longer in y than in x.
  auto elongation = [](const CellPattern& c) {
    double xx = 0, yy = 0;
    for (const auto& cell : c.cells) {
      Vec2 m = Vec2::Zero();
      for (const Vec2& v : cell) m += v / double(cell.size());
      for (const Vec2& v : cell) {
        xx += (v - m).x() * (v - m).x();
        yy += (v - m).y() * (v - m).y();
      }
    }
    return std::sqrt(yy / xx);
  };
  const double stretched = elongation(makeCellPattern(rs, fracture(24), 0));
  const double round = elongation(makeCellPattern(circleRings(4, 24, 1.0), fracture(24), 0));
  EXPECT_GT(stretched, 2.5);
  EXPECT_GT(round, 0.7);
  EXPECT_LT(round, 1.4);
}

TEST(FractureMetric, SectionChoosesTheRingAndSkipsPoles) {
  RingSet rs = circleRings(5, 24, 1.0, /*rootPole=*/true);
  for (int k = 3; k < 5; ++k)  // the tip rings are flattened ellipses
    for (Vec3& q : rs.rings[size_t(k)].points) q.y() *= 0.25;
  FractureParams p = fracture(3);
  p.section = 0;  // ring 0 is a pole: ring 1 (a circle) defines the metric
  Eigen::Matrix2d M = makeCellPattern(rs, p, 0).metric;
  M = M.transpose() * M;
  EXPECT_NEAR(M(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(M(1, 1), 1.0, 1e-12);
  p.section = 1;  // the tip ellipse
  M = makeCellPattern(rs, p, 0).metric;
  M = M.transpose() * M;
  EXPECT_NEAR(M(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(M(1, 1), 0.0625, 1e-12);
  // A flat card ring (out and back along a line) has no plane: the identity.
  RingSet card = circleRings(3, 24, 1.0);
  for (Ring& ring : card.rings)
    for (Vec3& q : ring.points) q.y() = 0;
  EXPECT_TRUE(makeCellPattern(card, p, 0).metric.isApprox(Eigen::Matrix2d::Identity()));
}

// The viewer's cell outlines and the strands' cells come from one ring (patternRingIndex). A pole at the
// section's ring with non-pole rings at equal distance either side: both take the rootward one (the pipeline
// used to draw the outlines on the tipward one while the metric came from the rootward one).
TEST(FractureMetric, OutlinesOnTheRingThatDefinesThePattern) {
  RingSet rs = circleRings(5, 24, 1.0);
  for (Vec3& q : rs.rings[1].points) q.y() *= 0.5;  // ring 1 wide in x, ring 3 wide in y: the metric
  for (Vec3& q : rs.rings[3].points) q.x() *= 0.5;  // says which of the two defined the cells
  for (Vec3& q : rs.rings[2].points) q = rs.rings[2].centroid;
  rs.rings[2].pole = true;
  FractureParams p = fracture(4);
  p.section = 0.5;  // round(0.5 · 4) = ring 2, the pole
  ASSERT_EQ(patternRingIndex(rs, p.section), 1);
  Eigen::Matrix2d M = makeCellPattern(rs, p, 0).metric;
  M = M.transpose() * M;
  EXPECT_NEAR(M(0, 0), 1.0, 1e-12);  // ring 1's shape, not ring 3's (0.25, 1)
  EXPECT_NEAR(M(1, 1), 0.25, 1e-12);

  const std::vector<std::vector<Vec3>> outlines = cellOutlinesOnSection(rs, p, 0);
  ASSERT_EQ(outlines.size(), 4u);
  Vec3 area = Vec3::Zero();
  for (const std::vector<Vec3>& outline : outlines) {
    ASSERT_GE(outline.size(), 3u);
    for (const Vec3& q : outline) EXPECT_NEAR(q.z(), rs.rings[1].centroid.z(), 1e-12);
    area += loopVectorArea(outline);
  }
  // They tile ring 1.
  EXPECT_NEAR((area - loopVectorArea(rs.rings[1].points)).norm(), 0.0, 1e-12);

  // Every ring collapsed: no ring to draw on.
  for (Ring& ring : rs.rings) ring.pole = true;
  EXPECT_EQ(patternRingIndex(rs, p.section), -1);
  EXPECT_TRUE(cellOutlinesOnSection(rs, p, 0).empty());
}

// --- cells on rings ---

TEST(FractureRings, CellsPartitionEveryRing) {
  std::vector<TestTube> tubes;
  tubes.push_back(cylinderTube());
  tubes.push_back(realTube(0.45, 1.2, 0.8));
  tubes.push_back(realTube(0.2, -0.6, 2.0));
  for (size_t ti = 0; ti < tubes.size(); ++ti) {
    const RingSet& rs = tubes[ti].rings;
    for (int K : {2, 7, 30}) {
      FractureParams p = fracture(K, uint64_t(11 + K));
      p.section = 0.5;
      const CellPattern cp = makeCellPattern(rs, p, int(ti));
      for (const Ring& ring : rs.rings) {
        const Vec3 whole = loopVectorArea(ring.points);
        Vec3 sum = Vec3::Zero();
        for (const auto& cell : cp.cells) {
          std::vector<Vec2> pat;
          const std::vector<Vec3> img = mapPolygonToRing(cell, ring, cp.n, &pat);
          ASSERT_EQ(img.size(), pat.size());
          ASSERT_GE(img.size(), cell.size());
          sum += loopVectorArea(img);
          // Every image vertex is the §7 point c + r·(R(θ) − c) of its pattern point.
          for (size_t v = 0; v < img.size(); ++v) {
            double r, theta;
            patternCoordinates(pat[v], cp.n, r, theta);
            const double a = theta / (2 * kPi) * cp.n;
            const int j0 = int(std::floor(a)) % cp.n, j1 = (j0 + 1) % cp.n;
            const double f = a - std::floor(a);
            const Vec3 expect =
                ring.centroid + r * ((1 - f) * ring.points[size_t(j0)] + f * ring.points[size_t(j1)] - ring.centroid);
            EXPECT_LT((img[v] - expect).norm(), 1e-12);
          }
        }
        EXPECT_LT((sum - whole).norm(), 1e-6 * whole.norm()) << ti << " K=" << K;
      }
    }
  }
}

// --- sub-tubes ---

TEST(FractureSubTubes, ShapesAreasAndSeparation) {
  const TestTube t = realTube(0.5, 1.0, 0.5);
  const int N = int(t.rings.rings.size()), n = 24;
  FractureParams p = fracture(6);
  p.separation = 0;
  const CellPattern cp = makeCellPattern(t.rings, p, 2);
  const std::vector<SubTube> flat = buildSubTubes(t.rings, cp, p);
  ASSERT_EQ(flat.size(), 6u);
  double total = 0;
  for (size_t i = 0; i < flat.size(); ++i) {
    const SubTube& st = flat[i];
    EXPECT_EQ(st.cell, int(i));
    EXPECT_NEAR(st.patternArea, area2(cp.cells[i]), 1e-15);
    total += st.patternArea;
    ASSERT_EQ(int(st.rings.rings.size()), N);
    ASSERT_EQ(int(st.rings.medialAxis.size()), N);
    ASSERT_EQ(int(st.rootPattern.size()), n);
    for (const Vec2& q : st.rootPattern) EXPECT_LT(distanceToBoundary(q, cp.cells[i]), 1e-12);  // on the cell edge
    for (int j = 1; j < n; ++j) {  // counter-clockwise, no two samples together (no doubled hairs)
      EXPECT_GT(cross2(st.rootPattern[size_t(j) - 1] - st.rootPattern[0], st.rootPattern[size_t(j)] - st.rootPattern[0]),
                -1e-15);
      EXPECT_GT((st.rootPattern[size_t(j)] - st.rootPattern[size_t(j) - 1]).norm(), 1e-6);
    }
    EXPECT_LT((st.rootPattern[0] - cp.cells[i][0]).norm(), 1e-15);  // starts at the cell's first vertex
    for (int k = 0; k < N; ++k) {
      const Ring& r = st.rings.rings[size_t(k)];
      ASSERT_EQ(int(r.points.size()), n);
      EXPECT_TRUE(r.where.empty());
      EXPECT_EQ(r.value, t.rings.rings[size_t(k)].value);
      EXPECT_EQ(r.centroid, st.rings.medialAxis[size_t(k)]);
      Vec3 c = Vec3::Zero();
      for (const Vec3& q : r.points) c += q / double(n);
      EXPECT_LT((c - r.centroid).norm(), 1e-12);
      // Sample j on every ring is the §7 image of the same pattern point rootPattern[j] (no sliding).
      for (int j = 0; j < n; ++j) {
        const std::vector<Vec3> img = mapPolygonToRing({st.rootPattern[size_t(j)]}, t.rings.rings[size_t(k)], n);
        ASSERT_EQ(img.size(), 1u);
        EXPECT_LT((r.points[size_t(j)] - img[0]).norm(), 1e-12);
      }
    }
  }
  EXPECT_NEAR(total, ngonArea(n), 1e-9);

  // Separation 0.3, taper 0.5: ring k is the unseparated one scaled about its centroid by
  // (1 − 0.3·t_k)(1 − 0.5·t_k²), t_k the arc-length fraction along the parent's centroids.
  p.separation = 0.3;
  p.taper = 0.5;
  const std::vector<SubTube> sep = buildSubTubes(t.rings, cp, p);
  std::vector<double> tk(size_t(N), 0.0);
  for (int k = 1; k < N; ++k)
    tk[size_t(k)] = tk[size_t(k) - 1] + (t.rings.rings[size_t(k)].centroid - t.rings.rings[size_t(k) - 1].centroid).norm();
  for (int k = 0; k < N; ++k) tk[size_t(k)] /= tk[size_t(N) - 1];
  for (size_t i = 0; i < sep.size(); ++i)
    for (int k = 0; k < N; ++k) {
      const double s = (1 - 0.3 * tk[size_t(k)]) * (1 - 0.5 * tk[size_t(k)] * tk[size_t(k)]);
      const Ring &a = flat[i].rings.rings[size_t(k)], &b = sep[i].rings.rings[size_t(k)];
      EXPECT_LT((a.centroid - b.centroid).norm(), 1e-12);
      for (int j = 0; j < n; ++j)
        EXPECT_LT(((b.points[size_t(j)] - b.centroid) - s * (a.points[size_t(j)] - a.centroid)).norm(), 1e-12);
    }
}

// --- strands ---

TEST(FractureStrands, CountsAndShares) {
  const TestTube t = realTube(0.6, 0.7, 0.3);
  for (int K : {2, 5, 13}) {
    FractureParams p = fracture(K, uint64_t(K) * 3);
    StrandParams sp;
    sp.hairsPerTube = 1001;
    std::vector<SubTube> subs;
    StrandSet s;
    buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 5, &subs);
    ASSERT_EQ(int(subs.size()), K);
    ASSERT_EQ(s.strands, 1001);
    EXPECT_EQ(s.pointsPerStrand, int(t.rings.rings.size()));
    EXPECT_EQ(s.positions.size(), size_t(1001) * s.pointsPerStrand * 3);
    EXPECT_EQ(s.clump.size(), 1001u);
    std::vector<double> areas;
    for (const SubTube& st : subs) areas.push_back(st.patternArea);
    const std::vector<int> expect = expectedShares(areas, 1001);
    std::vector<int> got(size_t(K), 0);
    for (int i = 0; i < s.strands; ++i) {
      ASSERT_LT(s.clump[size_t(i)], uint32_t(K));
      if (i > 0) {
        EXPECT_GE(s.clump[size_t(i)], s.clump[size_t(i) - 1]);  // concatenated in cell order
      }
      EXPECT_TRUE(s.flags[size_t(i)] & kStrandSubTube);
      ++got[s.clump[size_t(i)]];
    }
    EXPECT_EQ(got, expect) << K;
    // The first strands of each cell are its sub-tube's outer strands.
    for (int c = 0, first = 0; c < K; first += got[size_t(c)], ++c)
      for (int j = 0; j < std::min(24, got[size_t(c)]); ++j) EXPECT_TRUE(s.flags[size_t(first + j)] & kStrandOuter);
  }
  // Few hairs: every cell still gets one when the hairs allow it, and the total is always exact.
  const TestTube c = cylinderTube();
  FractureParams p = fracture(8);
  p.sites = {Vec2(0, 0), Vec2(0.9, 0), Vec2(0.95, 0.1), Vec2(0.95, -0.1), Vec2(-0.5, 0), Vec2(0, 0.5),
             Vec2(0, -0.5), Vec2(0.92, 0.05)};
  StrandParams sp;
  for (int hairs : {8, 9, 3}) {
    sp.hairsPerTube = hairs;
    StrandSet s;
    buildFracturedStrandsInto(s, c.mesh, c.rings, sp, p, 0);
    ASSERT_EQ(s.strands, hairs);
    std::vector<int> got(8, 0);
    for (int i = 0; i < s.strands; ++i) ++got[s.clump[size_t(i)]];
    if (hairs >= 8) {
      for (int g : got) EXPECT_GE(g, 1);
    }
  }
}

TEST(FractureStrands, DisabledOrOneCellIsThePlainTube) {
  const TestTube t = realTube(0.5, 1.0, 0.5);
  StrandParams sp;
  sp.hairsPerTube = 400;
  sp.upsample = 2;
  const StrandSet plain = buildStrands(t.mesh, t.rings, sp, 3);
  StrandSet s;
  FractureParams p = fracture(5);
  p.enabled = false;
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 3);
  EXPECT_TRUE(sameStrands(s, plain));
  p = fracture(1);
  std::vector<SubTube> subs(3);
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 3, &subs);
  EXPECT_TRUE(sameStrands(s, plain));
  EXPECT_TRUE(subs.empty());
  p = fracture(5);
  p.tubeCells = {{3, 1}};
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 3);
  EXPECT_TRUE(sameStrands(s, plain));
  EXPECT_EQ(s.pattern.count, 400 - int(t.rings.rings[0].points.size()));  // the whole tube's, kept
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 4);  // another tube is fractured
  EXPECT_FALSE(sameStrands(s, buildStrands(t.mesh, t.rings, sp, 4)));
  EXPECT_TRUE(s.pattern.u.empty());  // a fractured set holds no whole-tube pattern
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 3);  // and unfractured again, it is the plain tube
  EXPECT_TRUE(sameStrands(s, plain));
  // Degenerate inputs: empty, never a throw.
  buildFracturedStrandsInto(s, t.mesh, RingSet{}, sp, fracture(5), 0);
  EXPECT_EQ(s.strands, 0);
  sp.hairsPerTube = 0;
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, fracture(5), 0);
  EXPECT_EQ(s.strands, 0);
}

// The farthest any sub-tube strand point on ring k lies outside its cell's image on ring k (in the ring's
// plane), over every ring.
double worstLeak(const TestTube& t, double separation, int upsample) {
  FractureParams p = fracture(7, 21);
  p.separation = separation;
  StrandParams sp;
  sp.hairsPerTube = 700;
  sp.upsample = upsample;
  StrandSet s;
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 1);
  const CellPattern cp = makeCellPattern(t.rings, p, 1);
  EXPECT_EQ(s.strands, 700);
  double worst = 0;
  for (size_t k = 0; k < t.rings.rings.size(); ++k) {
    const Ring& ring = t.rings.rings[k];
    const PlaneChart chart(ring.points);
    std::vector<std::vector<Vec2>> images;
    for (const auto& cell : cp.cells) images.push_back(chart(mapPolygonToRing(cell, ring, cp.n)));
    for (int i = 0; i < s.strands; ++i) {
      const Vec2 q = chart(strandPoint(s, i, int(k) * upsample));
      const std::vector<Vec2>& img = images[s.clump[size_t(i)]];
      if (!strictlyInside(q, img)) worst = std::max(worst, distanceToBoundary(q, img));
    }
  }
  return worst;
}

TEST(FractureStrands, InsideTheirCellOnEveryRing) {
  // Round sections (the §7 map is a similarity per wedge, or nearly): inside up to float rounding.
  const TestTube cyl = cylinderTube();              // radius 0.5
  const TestTube round = realTube(1.0, 1.2, 0.8);   // radius 0.4, bent and twisted
  // Elliptic sections: images of straight cell edges kink where they cross wedge rays, and the straight
  // centre-to-edge blend of buildStrands can cut across a reflex kink; bounded (measured ≤ 0.75% of the minor
  // radius at aspect 0.45 over seeds and cell counts; ~20% at aspect 0.15, see fracture.h).
  const TestTube flat = realTube(0.45, 1.2, 0.8);   // minor radius 0.18
  for (double sep : {0.0, 0.3}) {
    EXPECT_LT(worstLeak(cyl, sep, 1), 1e-6) << sep;
    EXPECT_LT(worstLeak(round, sep, 1), 1e-6) << sep;
    EXPECT_LT(worstLeak(round, sep, 3), 1e-6) << sep;
    EXPECT_LT(worstLeak(flat, sep, 1), 0.01 * 0.18) << sep;
  }
}

TEST(FractureStrands, ParentCoordinatesAxisAndAttributes) {
  const TestTube t = realTube(0.5, 1.0, 0.5);
  ASSERT_EQ(t.mesh.cornerUV.size(), t.mesh.faceVerts.size());  // the tube has UVs to interpolate
  FractureParams p = fracture(6, 4);
  StrandParams sp;
  sp.hairsPerTube = 900;
  sp.upsample = 2;
  StrandSet s;
  buildFracturedStrandsInto(s, t.mesh, t.rings, sp, p, 2);
  const CellPattern cp = makeCellPattern(t.rings, p, 2);
  const std::vector<RootAttribute> outer = outerRootAttributes(t.mesh, t.rings.rings[0]);
  for (int i = 0; i < s.strands; ++i) {
    const double r = s.r[size_t(i)], theta = s.theta[size_t(i)];
    EXPECT_GE(r, 0);
    EXPECT_LE(r, 1);
    const Vec2 q = patternPoint(r, theta, cp.n);
    const uint32_t own = s.clump[size_t(i)];
    EXPECT_TRUE(uint32_t(cp.cellOf(q)) == own || insideWithin(q, cp.cells[own], 1e-6)) << i;
    const RootAttribute a = innerRootAttribute(outer, r, theta);
    EXPECT_NEAR(s.rootUV[size_t(i) * 2], a.uv.x(), 1e-5);
    EXPECT_NEAR(s.rootUV[size_t(i) * 2 + 1], a.uv.y(), 1e-5);
  }
  // The medial axis is the parent's (byte for byte what buildStrands gives the unfractured tube).
  const StrandSet plain = buildStrands(t.mesh, t.rings, sp, 2);
  EXPECT_TRUE(sameBytes(s.axis, plain.axis));
  EXPECT_TRUE(sameBytes(s.axisRadius, plain.axisRadius));
}

TEST(FractureStrands, Deterministic) {
  const TestTube t = realTube(0.5, 1.0, 0.5);
  StrandParams sp;
  sp.hairsPerTube = 500;
  StrandSet a, b, c;
  buildFracturedStrandsInto(a, t.mesh, t.rings, sp, fracture(5, 1), 0);
  buildFracturedStrandsInto(b, t.mesh, t.rings, sp, fracture(5, 1), 0);
  EXPECT_TRUE(sameStrands(a, b));
  EXPECT_EQ(makeCellPattern(t.rings, fracture(5, 1), 0).sites, makeCellPattern(t.rings, fracture(5, 1), 0).sites);
  // Another seed or another tube: other sites, other strands.
  EXPECT_NE(makeCellPattern(t.rings, fracture(5, 2), 0).sites, makeCellPattern(t.rings, fracture(5, 1), 0).sites);
  EXPECT_NE(makeCellPattern(t.rings, fracture(5, 1), 1).sites, makeCellPattern(t.rings, fracture(5, 1), 0).sites);
  buildFracturedStrandsInto(c, t.mesh, t.rings, sp, fracture(5, 2), 0);
  EXPECT_FALSE(sameBytes(a.positions, c.positions));
  // Reusing `out` (the restyle path) gives the same bytes as a fresh set.
  buildFracturedStrandsInto(c, t.mesh, t.rings, sp, fracture(5, 1), 0);
  EXPECT_TRUE(sameStrands(a, c));
}

// The building block the fractured path writes every cell with: a sub-tube's strands in place, at an offset of a
// bigger set, are byte for byte buildStrands of those rings alone, and the strands around them are not touched.
TEST(FractureStrands, SliceIsTheSubTubeBuiltAlone) {
  const TestTube t = realTube(0.5, 1.0, 0.5);
  const CellPattern cp = makeCellPattern(t.rings, fracture(4, 3), 0);
  FractureParams fp = fracture(4, 3);
  fp.separation = 0.4;
  fp.taper = 0.5;
  const std::vector<SubTube> subs = buildSubTubes(t.rings, cp, fp);
  ASSERT_EQ(subs.size(), 4u);
  for (int upsample : {1, 3}) {
    StrandParams sp;
    sp.hairsPerTube = 300;
    sp.upsample = upsample;
    sp.project = false;
    sp.seed = 11;
    const StrandSet alone = buildStrands(t.mesh, subs[2].rings, sp, 5);
    ASSERT_EQ(alone.strands, 300);
    const int P = alone.pointsPerStrand;

    StrandSet big;
    resizeStrandSet(big, 1000, P);
    std::fill(big.positions.begin(), big.positions.end(), -7.0f);
    std::fill(big.flags.begin(), big.flags.end(), 99u);
    big.blend.source.assign(1000, -9);
    big.blend.r.assign(1000, 0.0f);
    big.blend.theta.assign(1000, 0.0f);
    const std::vector<std::pair<double, double>> inner =
        innerCoordinates(300 - 24, sp.density, sp.jitter, sp.seed, 5);
    StrandBlend::Piece piece;
    StrandSlice slice;
    slice.base = 400;
    slice.inner = &inner;
    slice.piece = &piece;
    ASSERT_TRUE(buildStrandSlice(big, t.mesh, subs[2].rings, sp, 5, slice));
    EXPECT_TRUE(slice.described);
    auto part = [](const std::vector<float>& v, size_t from, size_t count) {
      return std::vector<float>(v.begin() + ptrdiff_t(from), v.begin() + ptrdiff_t(from + count));
    };
    const size_t pts = size_t(P);
    EXPECT_TRUE(sameBytes(part(big.positions, 400 * pts * 3, 300 * pts * 3), alone.positions));
    EXPECT_TRUE(sameBytes(part(big.t, 400 * pts, 300 * pts), alone.t));
    EXPECT_TRUE(sameBytes(part(big.width, 400 * pts, 300 * pts), alone.width));
    EXPECT_TRUE(sameBytes(part(big.r, 400, 300), alone.r));
    EXPECT_TRUE(sameBytes(part(big.theta, 400, 300), alone.theta));
    EXPECT_TRUE(sameBytes(part(big.rootUV, 800, 600), alone.rootUV));
    EXPECT_TRUE(sameBytes(std::vector<uint32_t>(big.flags.begin() + 400, big.flags.begin() + 700), alone.flags));
    // Its blend: the piece is the set's only piece, the per-strand entries at the offset.
    ASSERT_EQ(alone.blend.pieces.size(), 1u);
    EXPECT_TRUE(sameBytes(piece.ringStrands, alone.blend.pieces[0].ringStrands));
    EXPECT_TRUE(sameBytes(piece.axis, alone.blend.pieces[0].axis));
    EXPECT_EQ(piece.ringSamples, 24);
    EXPECT_TRUE(sameBytes(std::vector<int32_t>(big.blend.source.begin() + 400, big.blend.source.begin() + 700),
                          alone.blend.source));
    EXPECT_TRUE(sameBytes(part(big.blend.r, 400, 300), alone.blend.r));
    // Nothing outside [400, 700) written; the set's own axis left alone (a fractured tube's is its parent's).
    EXPECT_EQ(big.positions[400 * pts * 3 - 1], -7.0f);
    EXPECT_EQ(big.positions[700 * pts * 3], -7.0f);
    EXPECT_EQ(big.flags[399], 99u);
    EXPECT_EQ(big.flags[700], 99u);
    EXPECT_EQ(big.blend.source[399], -9);
    EXPECT_EQ(big.blend.source[700], -9);
    EXPECT_TRUE(big.axis.empty());

    // It does not fit, or the points differ: false.
    slice.base = 800;
    EXPECT_FALSE(buildStrandSlice(big, t.mesh, subs[2].rings, sp, 5, slice));
    StrandSet other;
    resizeStrandSet(other, 1000, P + 1);
    slice.base = 0;
    EXPECT_FALSE(buildStrandSlice(other, t.mesh, subs[2].rings, sp, 5, slice));
  }
}

// patternCoordinates skips the wedges a cross product rules out before dividing: points on the wedge rays, at
// the corners, at the origin and just off a ray still come back to their (r, θ).
TEST(FracturePattern, CoordinatesOnRaysAndCorners) {
  for (int n : {3, 4, 7, 24}) {
    for (int j = 0; j < n; ++j) {
      for (double r : {1.0, 0.5, 1e-9}) {
        const double theta = 2 * 3.14159265358979323846 * j / n;
        double rr, tt;
        patternCoordinates(patternPoint(r, theta, n), n, rr, tt);
        EXPECT_NEAR(rr, r, 1e-12 * std::max(1.0, r)) << n << " " << j;
        const double d = std::fabs(tt - theta);
        EXPECT_LT(std::min(d, 2 * 3.14159265358979323846 - d), 1e-9) << n << " " << j << " " << r;
      }
    }
    double rr = 1, tt = 1;
    patternCoordinates(Vec2::Zero(), n, rr, tt);
    EXPECT_EQ(rr, 0);
    EXPECT_EQ(tt, 0);
  }
}

TEST(FractureSource, NoLibmTrigonometry) {
  std::ifstream in(std::string(HT_FIXTURES_DIR) + "/../../wasm/src/style/fracture.cpp");
  ASSERT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string src = ss.str();
  for (const char* banned : {"std::sin", "std::cos", "std::tan", "std::atan", "std::log", "std::pow", "std::exp",
                             "std::hypot", " sin(", " cos(", "atan2("})
    EXPECT_EQ(src.find(banned), std::string::npos) << banned;
}
