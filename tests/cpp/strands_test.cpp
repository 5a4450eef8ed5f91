// Outer and inner strands, projection and attributes (docs/method.md §6–8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "hairtubes/isolines.h"
#include "hairtubes/rng.h"
#include "hairtubes/strands.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

const double kPi = 3.14159265358979323846;

// The closest point over every face (brute force): the reference for the local search.
SurfaceHit bruteClosest(const PolyMesh& mesh, const Vec3& p) {
  FaceAdjacency none;
  none.start.assign(mesh.faceCount() + 1, 0);
  SurfaceHit best;
  best.distance = std::numeric_limits<double>::infinity();
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    const SurfaceHit h = closestSurfacePointNear(mesh, none, p, f);
    if (h.distance < best.distance) best = h;
  }
  return best;
}

// Rings on a tubegen cylinder (axis z, from 0 to l): ring k at z_k = l·k/(N−1) through the mesh's vertex
// columns (so every ring point lies on the polygonal surface), ring k's start rotated by `shift·k` columns
// (a twisted parameterization gives helical outer strands). SurfacePoints by brute force.
struct Cyl {
  PolyMesh mesh;
  RingSet rings;
  double radius = 0, length = 0;
};

Cyl cylinderRings(double r, double l, int around, int along, int N, int shift = 0) {
  Cyl c;
  c.radius = r;
  c.length = l;
  c.mesh = tubegen::makeCylinder(r, l, around, along);
  std::vector<Vec2> cols;  // (x, y) of the bottom vertices, sorted by angle
  for (const Vec3& p : c.mesh.positions)
    if (std::fabs(p.z()) < 1e-9 * l) cols.emplace_back(p.x(), p.y());
  std::sort(cols.begin(), cols.end(),
            [](const Vec2& a, const Vec2& b) { return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x()); });
  const int n = int(cols.size());
  for (int k = 0; k < N; ++k) {
    Ring ring;
    const double z = l * k / (N - 1);
    for (int j = 0; j < n; ++j) {
      const Vec2& xy = cols[size_t((j + shift * k) % n)];
      const Vec3 p(xy.x(), xy.y(), z);
      ring.points.push_back(p);
      ring.where.push_back(bruteClosest(c.mesh, p).where);
      ring.centroid += p / double(n);
    }
    c.rings.rings.push_back(ring);
    c.rings.medialAxis.push_back(ring.centroid);
  }
  return c;
}

// Hand-built circular rings, no mesh: radius(k), centre on the z axis, optional twist per ring (radians).
RingSet circleRings(int N, int n, double (*radius)(int), double twistPerRing = 0) {
  RingSet rs;
  for (int k = 0; k < N; ++k) {
    Ring ring;
    for (int j = 0; j < n; ++j) {
      const double a = 2 * kPi * j / n + twistPerRing * k;
      ring.points.emplace_back(radius(k) * std::cos(a), radius(k) * std::sin(a), 0.25 * k);
    }
    ring.centroid = Vec3(0, 0, 0.25 * k);
    ring.pole = radius(k) == 0;
    rs.rings.push_back(ring);
  }
  return rs;
}

double unitRadius(int) { return 1.0; }
double taperedRadius(int k) { return k == 8 ? 0.0 : 1.0 - 0.1 * k; }  // N = 9: the tip is a pole

Vec3 point(const StrandSet& s, int strand, int i) {
  const float* p = &s.positions[(size_t(strand) * s.pointsPerStrand + i) * 3];
  return Vec3(p[0], p[1], p[2]);
}

bool sameFloats(const std::vector<float>& x, const std::vector<float>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

// Byte for byte, the float arrays of two sets (positions, t, width, r, θ, root UV, colour), naming the first that
// differs.
testing::AssertionResult sameStrandArrays(const StrandSet& a, const StrandSet& b) {
  const std::pair<const char*, std::vector<float> StrandSet::*> arrays[] = {
      {"positions", &StrandSet::positions}, {"t", &StrandSet::t},         {"width", &StrandSet::width},
      {"r", &StrandSet::r},                 {"theta", &StrandSet::theta}, {"rootUV", &StrandSet::rootUV},
      {"color", &StrandSet::color}};
  for (const auto& [name, array] : arrays)
    if (!sameFloats(a.*array, b.*array)) return testing::AssertionFailure() << name << " differ";
  return testing::AssertionSuccess();
}

}  // namespace

TEST(Strands, CountsAndShapes) {
  const RingSet rs = circleRings(9, 16, unitRadius);
  StrandParams p;
  p.hairsPerTube = 200;
  const StrandSet s = buildStrands(PolyMesh{}, rs, p, 0);
  EXPECT_EQ(s.strands, 200);
  EXPECT_EQ(s.pointsPerStrand, 9);
  EXPECT_EQ(s.positions.size(), 200u * 9 * 3);
  EXPECT_EQ(s.t.size(), 200u * 9);
  EXPECT_EQ(s.width.size(), 200u * 9);
  EXPECT_EQ(s.r.size(), 200u);
  EXPECT_EQ(s.theta.size(), 200u);
  EXPECT_EQ(s.flags.size(), 200u);
  EXPECT_EQ(s.rootUV.size(), 400u);
  EXPECT_EQ(s.color.size(), 600u);
  int outer = 0;
  for (int i = 0; i < s.strands; ++i) outer += (s.flags[i] & kStrandOuter) ? 1 : 0;
  EXPECT_EQ(outer, 16);
  p.upsample = 3;
  EXPECT_EQ(buildStrands(PolyMesh{}, rs, p, 0).pointsPerStrand, 8 * 3 + 1);
  // Degenerate inputs give an empty set, never a crash.
  EXPECT_EQ(buildStrands(PolyMesh{}, RingSet{}, p, 0).strands, 0);
  p.hairsPerTube = 0;
  EXPECT_EQ(buildStrands(PolyMesh{}, rs, p, 0).strands, 0);
}

TEST(Strands, OuterStrandsAreRingPointsExactly) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9, 1);
  StrandParams p;
  p.hairsPerTube = 100;
  const StrandSet s = buildStrands(c.mesh, c.rings, p, 4);
  const int n = int(c.rings.rings[0].points.size());
  ASSERT_EQ(n, 16);
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(s.flags[j], uint32_t(kStrandOuter));
    EXPECT_EQ(s.r[j], 1.0f);
    EXPECT_FLOAT_EQ(s.theta[j], float(2 * kPi * j / n));
    for (int k = 0; k < 9; ++k)
      for (int d = 0; d < 3; ++d)
        EXPECT_EQ(s.positions[(size_t(j) * 9 + k) * 3 + d], float(c.rings.rings[k].points[j][d]));
  }
  for (int i = n; i < s.strands; ++i) EXPECT_EQ(s.flags[i], 0u);
}

TEST(Strands, FewerHairsThanRingPointsAreEvenlySpacedOuterStrands) {
  const RingSet rs = circleRings(5, 16, unitRadius);
  StrandParams p;
  p.hairsPerTube = 5;
  const StrandSet s = buildStrands(PolyMesh{}, rs, p, 0);
  ASSERT_EQ(s.strands, 5);
  const int expectJ[5] = {0, 3, 6, 9, 12};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(s.flags[i], uint32_t(kStrandOuter));
    EXPECT_FLOAT_EQ(s.theta[i], float(2 * kPi * expectJ[i] / 16));
    EXPECT_EQ(point(s, i, 2), rs.rings[2].points[expectJ[i]].cast<float>().cast<double>());
  }
}

TEST(Strands, InnerStrandsStayInsideTheTube) {
  for (double twist : {0.0, 0.3}) {
    const RingSet rs = circleRings(9, 12, taperedRadius, twist);
    StrandParams p;
    p.hairsPerTube = 3000;
    p.upsample = 1;
    const StrandSet s = buildStrands(PolyMesh{}, rs, p, 2);
    for (int i = 12; i < s.strands; ++i) {
      EXPECT_GE(s.r[i], 0.0f);
      EXPECT_LE(s.r[i], 1.0f);
      for (int k = 0; k < 9; ++k) {
        const Vec3 x = point(s, i, k);
        // Positions are floats: 1e-6 absolute at unit scale is a few ulps.
        ASSERT_LE(std::hypot(x.x(), x.y()), taperedRadius(k) + 1e-6) << i << " " << k;
        ASSERT_NEAR(x.z(), 0.25 * k, 1e-6);
      }
      // The pole tip: every strand ends on the axis.
      EXPECT_NEAR(std::hypot(point(s, i, 8).x(), point(s, i, 8).y()), 0.0, 1e-7);
    }
  }
}

TEST(Strands, InnerStrandsNeverCross) {
  // A straight, twisted tube of equal circles: each ring is a rigid rotation of the first, so the
  // cross-section distance between two inner strands must be the same on every ring.
  const RingSet rs = circleRings(9, 24, unitRadius, 0.2);
  StrandParams p;
  p.hairsPerTube = 400;
  const StrandSet s = buildStrands(PolyMesh{}, rs, p, 5);
  for (int a = 24; a < s.strands; a += 7)
    for (int b = a + 1; b < s.strands; b += 13) {
      const Vec3 d0 = point(s, a, 0) - point(s, b, 0);
      const double dist0 = std::hypot(d0.x(), d0.y());
      for (int k = 1; k < 9; ++k) {
        const Vec3 d = point(s, a, k) - point(s, b, k);
        ASSERT_NEAR(std::hypot(d.x(), d.y()), dist0, 2e-6) << a << " " << b << " " << k;
      }
    }
  // Tapered, untwisted: distances scale with the ring radius.
  const RingSet tap = circleRings(9, 24, taperedRadius);
  const StrandSet t = buildStrands(PolyMesh{}, tap, p, 5);
  for (int a = 24; a < t.strands; a += 11) {
    const int b = a + 5 < t.strands ? a + 5 : 24;
    const Vec3 d0 = point(t, a, 0) - point(t, b, 0);
    for (int k = 1; k < 8; ++k) {
      const Vec3 d = point(t, a, k) - point(t, b, k);
      ASSERT_NEAR(std::hypot(d.x(), d.y()), taperedRadius(k) * std::hypot(d0.x(), d0.y()), 2e-6);
    }
  }
}

TEST(Strands, InnerPositionMatchesTheFormula) {
  // c_k + r·(R_k(θ) − c_k) with R_k at parametric position θ·n/2π, from innerCoordinates.
  const RingSet rs = circleRings(4, 10, taperedRadius, 0.1);
  StrandParams p;
  p.hairsPerTube = 50;
  p.seed = 99;
  const StrandSet s = buildStrands(PolyMesh{}, rs, p, 7);
  const auto rt = innerCoordinates(40, p.density, p.jitter, 99, 7);
  for (int i = 0; i < 40; ++i) {
    const double r = rt[i].first, theta = rt[i].second;
    EXPECT_EQ(s.r[10 + i], float(r));
    const double a = theta / (2 * kPi) * 10;
    const int j0 = int(std::floor(a)) % 10, j1 = (j0 + 1) % 10;
    const double f = a - std::floor(a);
    for (int k = 0; k < 4; ++k) {
      Vec3 c = Vec3::Zero();
      for (const Vec3& q : rs.rings[k].points) c += q / 10.0;
      const Vec3 R = (1 - f) * rs.rings[k].points[j0] + f * rs.rings[k].points[j1];
      const Vec3 expect = c + r * (R - c);
      EXPECT_LT((point(s, 10 + i, k) - expect).norm(), 1e-6);
    }
  }
}

TEST(InnerCoordinates, DeterministicInRangeAndSeeded) {
  const Ramp uniform;
  const auto a = innerCoordinates(5000, uniform, 0.5, 42, 3);
  const auto b = innerCoordinates(5000, uniform, 0.5, 42, 3);
  ASSERT_EQ(a.size(), 5000u);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])));
  for (const auto& rt : a) {
    EXPECT_GE(rt.first, 0.0);
    EXPECT_LE(rt.first, 1.0);
    EXPECT_GE(rt.second, 0.0);
    EXPECT_LT(rt.second, 2 * kPi);
  }
  const auto c = innerCoordinates(5000, uniform, 0.5, 43, 3);
  const auto d = innerCoordinates(5000, uniform, 0.5, 42, 4);
  int sameC = 0, sameD = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sameC += a[i] == c[i];
    sameD += a[i] == d[i];
  }
  EXPECT_EQ(sameC, 0);
  EXPECT_EQ(sameD, 0);
  EXPECT_TRUE(innerCoordinates(0, uniform, 0.5, 1, 1).empty());
}

// A kept pattern gives the coordinates a fresh call gives, byte for byte: reused when only the density changes,
// made again (and kept) when the count, jitter, seed or tube does.
TEST(InnerCoordinates, AKeptPatternGivesTheSameCoordinates) {
  const Ramp uniform;
  Ramp ramp;
  ramp.keys = {{0, 0.3}, {0.7, 1}, {1, 1}};
  ramp.interp = Ramp::Interp::Smooth;
  auto same = [](const std::vector<std::pair<double, double>>& x, const std::vector<std::pair<double, double>>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  struct Call {
    int count;
    const Ramp* density;
    double jitter;
    uint64_t seed;
    int tube;
  };
  const Call calls[] = {{3000, &uniform, 0.5, 42, 3},  {3000, &ramp, 0.5, 42, 3}, {3000, &uniform, 0.5, 42, 3},
                        {2999, &uniform, 0.5, 42, 3},  {2999, &uniform, 0.2, 42, 3}, {2999, &uniform, 2.0, 42, 3},
                        {2999, &uniform, 1.0, 42, 3},  {2999, &ramp, 1.0, 43, 3},   {2999, &ramp, 1.0, 43, 4},
                        {2999, &ramp, std::nan(""), 43, 4}, {2999, &uniform, 0.0, 43, 4}};
  SunflowerPattern kept;
  for (const Call& c : calls) {
    const auto fresh = innerCoordinates(c.count, *c.density, c.jitter, c.seed, c.tube);
    EXPECT_TRUE(same(innerCoordinates(c.count, *c.density, c.jitter, c.seed, c.tube, &kept), fresh))
        << c.count << " " << c.jitter << " " << c.seed << " " << c.tube;
    EXPECT_EQ(kept.count, c.count);
    EXPECT_EQ(kept.u.size(), size_t(c.count));
  }
  // Nothing to make: the kept pattern is left alone.
  EXPECT_TRUE(innerCoordinates(0, uniform, 0.5, 1, 1, &kept).empty());
  EXPECT_EQ(kept.count, 2999);
}

// A set built again in place after a density change (its pattern kept) is the set a fresh build gives.
TEST(Strands, ADensityRestyleInPlaceIsAFreshBuild) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9, 1);
  StrandParams p;
  p.hairsPerTube = 1000;
  p.jitter = 0.7;
  p.seed = 1234;
  StrandSet inPlace;
  buildStrandsInto(inPlace, c.mesh, c.rings, p, 6);
  ASSERT_EQ(inPlace.pattern.count, 1000 - 16);
  p.density.keys = {{0, 0.3}, {0.7, 1}, {1, 1}};
  p.density.interp = Ramp::Interp::Smooth;
  buildStrandsInto(inPlace, c.mesh, c.rings, p, 6);
  EXPECT_TRUE(sameStrandArrays(inPlace, buildStrands(c.mesh, c.rings, p, 6)));
}

TEST(InnerCoordinates, NoJitterIsTheSunflower) {
  // jitter 0: u_i = (i+½)/M exactly, so r_i = √u_i, and consecutive θ differ by the golden fraction.
  const int M = 1000;
  const auto rt = innerCoordinates(M, Ramp{}, 0.0, 5, 0);
  const double invPhi = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < M; ++i) {
    EXPECT_NEAR(rt[i].first, std::sqrt((i + 0.5) / M), 1e-4);
    if (i > 0) {
      double d = (rt[i].second - rt[i - 1].second) / (2 * kPi) - invPhi;
      d -= std::round(d);
      EXPECT_NEAR(d, 0.0, 1e-9);
    }
  }
  // Uniform coverage of the disc: a quarter of the points inside r = ½ (area ¼), half in each half-plane.
  int inside = 0, upper = 0;
  for (const auto& p : innerCoordinates(M, Ramp{}, 0.5, 5, 0)) {
    inside += p.first < 0.5;
    upper += p.second < kPi;
  }
  EXPECT_NEAR(inside, M / 4, 3);
  EXPECT_NEAR(upper, M / 2, 25);
}

TEST(Projection, OnSurfacePointsAreUnchanged) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9);
  const FaceAdjacency adj = faceAdjacency(c.mesh);
  Rng rng(3);
  for (int i = 0; i < 500; ++i) {
    SurfacePoint sp;
    sp.face = uint32_t(rng.next() % c.mesh.faceCount());
    sp.corner = uint32_t(rng.next() % c.mesh.faceSize(sp.face));
    sp.b1 = rng.uniform() * 0.5;
    sp.b2 = rng.uniform() * 0.5;
    const Vec3 x = surfacePosition(c.mesh, sp);
    const SurfaceHit h = closestSurfacePointNear(c.mesh, adj, x, sp.face);
    ASSERT_TRUE(h.found);
    EXPECT_LT(h.distance, 1e-14);
    EXPECT_LT((h.position - x).norm(), 1e-14);
    EXPECT_LT((surfacePosition(c.mesh, h.where) - x).norm(), 1e-14);
  }
  // buildStrands with projection on but nothing moved: outer strands stay the ring points exactly.
  StrandParams p;
  p.hairsPerTube = 16;
  p.project = true;
  const StrandSet s = buildStrands(c.mesh, c.rings, p, 0);
  for (int j = 0; j < 16; ++j)
    for (int k = 0; k < 9; ++k) EXPECT_EQ(point(s, j, k), c.rings.rings[k].points[j].cast<float>().cast<double>());
}

TEST(Projection, LocalSearchFindsTheGlobalClosestPoint) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9);
  const FaceAdjacency adj = faceAdjacency(c.mesh);
  Rng rng(8);
  for (int i = 0; i < 300; ++i) {
    SurfacePoint sp{uint32_t(rng.next() % c.mesh.faceCount()), 0, 0.3, 0.3};
    sp.corner = uint32_t(rng.next() % c.mesh.faceSize(sp.face));
    // Off the surface by up to 10 % of the radius, inwards or outwards.
    const Vec3 x = surfacePosition(c.mesh, sp);
    const Vec3 radial(x.x(), x.y(), 0);
    const Vec3 q = x + rng.uniform(-0.05, 0.05) * radial.normalized() + Vec3(0, 0, rng.uniform(-0.1, 0.1));
    const SurfaceHit h = closestSurfacePointNear(c.mesh, adj, q, sp.face);
    EXPECT_NEAR(h.distance, bruteClosest(c.mesh, q).distance, 1e-12);
  }
}

TEST(Projection, SmoothedOuterStrandsReturnToTheSurface) {
  // Helical outer strands (one column per ring): smoothing cuts the chords inward, projection puts every
  // interior point back on the surface; root and tip are fixed.
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9, 1);
  StrandParams p;
  p.hairsPerTube = 16;
  p.smoothingIterations = 8;
  p.smoothingStrength = 0.5;
  p.project = false;
  const StrandSet raw = buildStrands(c.mesh, c.rings, p, 0);
  p.project = true;
  const StrandSet proj = buildStrands(c.mesh, c.rings, p, 0);
  double maxRawOff = 0;
  for (int j = 0; j < 16; ++j) {
    for (int k : {0, 8}) {
      EXPECT_EQ(point(proj, j, k), c.rings.rings[k].points[j].cast<float>().cast<double>());
      EXPECT_EQ(point(raw, j, k), c.rings.rings[k].points[j].cast<float>().cast<double>());
    }
    for (int k = 1; k < 8; ++k) {
      maxRawOff = std::max(maxRawOff, bruteClosest(c.mesh, point(raw, j, k)).distance);
      // Stored as float: the surface distance of the rounded point is a few ulps of the scale.
      EXPECT_LT(bruteClosest(c.mesh, point(proj, j, k)).distance, 1e-6);
    }
  }
  EXPECT_GT(maxRawOff, 1e-3);  // smoothing really moved the points off the surface
  // In double precision (before the float store) the projection is exact: check it directly.
  const FaceAdjacency adj = faceAdjacency(c.mesh);
  const Vec3 q = point(raw, 3, 4);
  const SurfaceHit h = closestSurfacePointNear(c.mesh, adj, q, c.rings.rings[4].where[3].face);
  EXPECT_LT(bruteClosest(c.mesh, h.position).distance, 1e-9 * c.radius);
  // Inner strands built from the projected outer ones stay inside the tube.
  p.hairsPerTube = 300;
  const StrandSet all = buildStrands(c.mesh, c.rings, p, 0);
  for (int i = 16; i < all.strands; ++i)
    for (int k = 0; k < 9; ++k) {
      const Vec3 x = point(all, i, k);
      EXPECT_LE(std::hypot(x.x(), x.y()), c.radius + 1e-6);
    }
}

TEST(Strands, ArcLengthParameterAndWidth) {
  const RingSet rs = circleRings(9, 12, taperedRadius, 0.3);
  StrandParams p;
  p.hairsPerTube = 500;
  p.upsample = 4;
  p.rootWidth = 0.02;
  p.taper = Ramp{{{0.0, 1.0}, {0.5, 0.8}, {1.0, 0.1}}, Ramp::Interp::Smooth};
  const StrandSet s = buildStrands(PolyMesh{}, rs, p, 1);
  const int P = s.pointsPerStrand;
  ASSERT_EQ(P, 33);
  for (int i = 0; i < s.strands; ++i) {
    const float* t = &s.t[size_t(i) * P];
    EXPECT_EQ(t[0], 0.0f);
    EXPECT_EQ(t[P - 1], 1.0f);
    double total = 0;
    for (int q = 1; q < P; ++q) total += (point(s, i, q) - point(s, i, q - 1)).norm();
    double cum = 0;
    for (int q = 1; q < P; ++q) {
      ASSERT_GE(t[q], t[q - 1]);
      cum += (point(s, i, q) - point(s, i, q - 1)).norm();
      EXPECT_NEAR(t[q], cum / total, 1e-5);
    }
    for (int q = 0; q < P; ++q)
      EXPECT_EQ(s.width[size_t(i) * P + q], float(0.02 * p.taper.eval(double(t[q]))));
  }
  EXPECT_FLOAT_EQ(s.width[0], 0.02f);
  EXPECT_FLOAT_EQ(s.width[P - 1], 0.002f);
}

// Without per-point widths (the pipeline's sets: StrandParams::perPointWidth) the set keeps none and everything else
// is the same; strandWidths of its t gives what the stage writes, for a smooth, a linear and a constant taper, open
// and closed (periodic) strands.
TEST(Strands, WidthsAreAFunctionOfT) {
  const Ramp tapers[] = {Ramp{{{0.0, 1.0}, {0.5, 0.8}, {1.0, 0.1}}, Ramp::Interp::Smooth},
                         Ramp{{{0.0, 1.0}, {1.0, 0.2}}, Ramp::Interp::Linear}, Ramp{{{0.0, 0.7}}, Ramp::Interp::Linear}};
  for (bool periodic : {false, true}) {
    RingSet rs = circleRings(9, 12, periodic ? unitRadius : taperedRadius, 0.3);
    rs.periodic = periodic;
    for (const Ramp& taper : tapers) {
      StrandParams p;
      p.hairsPerTube = 300;
      p.upsample = 3;
      p.rootWidth = 0.02;
      p.taper = taper;
      const StrandSet with = buildStrands(PolyMesh{}, rs, p, 1);
      p.perPointWidth = false;
      const StrandSet without = buildStrands(PolyMesh{}, rs, p, 1);
      ASSERT_EQ(with.width.size(), with.t.size());
      EXPECT_TRUE(without.width.empty());
      EXPECT_EQ(without.positions, with.positions);
      EXPECT_EQ(without.t, with.t);
      std::vector<float> made(with.t.size());
      strandWidths(without.t.data(), made.size(), periodic, 0.02, taper, made.data());
      EXPECT_EQ(made, with.width) << (periodic ? "closed" : "open");
    }
  }
}

TEST(Strands, UpsampleKeepsRingPointsAndIsCatmullRom) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9, 1);
  StrandParams p;
  p.hairsPerTube = 200;
  p.project = false;
  const StrandSet one = buildStrands(c.mesh, c.rings, p, 0);
  p.upsample = 3;
  const StrandSet three = buildStrands(c.mesh, c.rings, p, 0);
  for (int i = 0; i < 200; ++i)
    for (int k = 0; k < 9; ++k) EXPECT_EQ(point(three, i, 3 * k), point(one, i, k));
  // Uniform Catmull–Rom at s = ⅓ of an interior interval: weights (−2, 21, 12, −1)/54... check one point.
  const int i = 50, k = 3;
  const double s = 1.0 / 3, s2 = s * s, s3 = s2 * s;
  const Vec3 expect = 0.5 * ((-s + 2 * s2 - s3) * point(one, i, k - 1) + (2 - 5 * s2 + 3 * s3) * point(one, i, k) +
                             (s + 4 * s2 - 3 * s3) * point(one, i, k + 1) + (-s2 + s3) * point(one, i, k + 2));
  EXPECT_LT((point(three, i, 3 * k + 1) - expect).norm(), 1e-6);
  // With projection, the inserted points of outer strands lie on the surface too.
  p.project = true;
  const StrandSet onSurf = buildStrands(c.mesh, c.rings, p, 0);
  for (int j = 0; j < 16; ++j)
    for (int q = 0; q < onSurf.pointsPerStrand; ++q)
      EXPECT_LT(bruteClosest(c.mesh, point(onSurf, j, q)).distance, 1e-6);
}

TEST(Strands, RootUVAndColourComeFromTheMesh) {
  Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9);
  // UV = (x, z) and colour = (x+1, y+1, z)/2 of each corner's vertex: linear in position, so the fan
  // interpolation on the planar quads reproduces them exactly at every surface point.
  c.mesh.cornerUV.clear();
  for (uint32_t v : c.mesh.faceVerts) c.mesh.cornerUV.emplace_back(c.mesh.positions[v].x(), c.mesh.positions[v].z());
  for (const Vec3& x : c.mesh.positions) c.mesh.vertexColor.push_back(0.5 * Vec3(x.x() + 1, x.y() + 1, x.z()));
  StrandParams p;
  p.hairsPerTube = 300;
  const StrandSet s = buildStrands(c.mesh, c.rings, p, 0);
  const int n = 16;
  std::vector<Vec2> uv(n);
  std::vector<Vec3> col(n);
  Vec2 meanUV = Vec2::Zero();
  Vec3 meanCol = Vec3::Zero();
  for (int j = 0; j < n; ++j) {
    const Vec3& x = c.rings.rings[0].points[j];
    uv[j] = Vec2(x.x(), x.z());
    col[j] = 0.5 * Vec3(x.x() + 1, x.y() + 1, x.z());
    EXPECT_NEAR(s.rootUV[2 * j], uv[j].x(), 1e-6);
    EXPECT_NEAR(s.rootUV[2 * j + 1], uv[j].y(), 1e-6);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.color[3 * j + d], col[j][d], 1e-6);
    meanUV += uv[j] / n;
    meanCol += col[j] / n;
  }
  // Inner strands: interpolated at θ between outer strands, then toward the ring-0 mean by r.
  for (int i = n; i < s.strands; ++i) {
    const double a = double(s.theta[i]) / (2 * kPi) * n;
    const int j0 = int(std::floor(a)) % n, j1 = (j0 + 1) % n;
    const double f = a - std::floor(a), r = s.r[i];
    const Vec2 e = meanUV + r * ((1 - f) * uv[j0] + f * uv[j1] - meanUV);
    EXPECT_NEAR(s.rootUV[2 * i], e.x(), 1e-5);
    EXPECT_NEAR(s.rootUV[2 * i + 1], e.y(), 1e-5);
    const Vec3 ec = meanCol + r * ((1 - f) * col[j0] + f * col[j1] - meanCol);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.color[3 * i + d], ec[d], 1e-5);
  }
  // No attributes on the mesh: UV (0,0), colour (1,1,1).
  const Cyl bare = cylinderRings(0.5, 2.0, 16, 8, 9);
  PolyMesh plain = bare.mesh;
  plain.cornerUV.clear();
  plain.vertexColor.clear();
  const StrandSet b = buildStrands(plain, bare.rings, p, 0);
  for (int i = 0; i < b.strands; ++i) {
    EXPECT_EQ(b.rootUV[2 * i], 0.0f);
    EXPECT_EQ(b.rootUV[2 * i + 1], 0.0f);
    for (int d = 0; d < 3; ++d) EXPECT_FLOAT_EQ(b.color[3 * i + d], 1.0f);
  }
}

TEST(Strands, BitwiseDeterministic) {
  const Cyl c = cylinderRings(0.5, 2.0, 16, 8, 9, 1);
  StrandParams p;
  p.hairsPerTube = 1000;
  p.smoothingIterations = 3;
  p.upsample = 2;
  p.jitter = 0.7;
  p.seed = 1234;
  const StrandSet a = buildStrands(c.mesh, c.rings, p, 6);
  const StrandSet b = buildStrands(c.mesh, c.rings, p, 6);
  EXPECT_TRUE(sameStrandArrays(a, b));
  EXPECT_EQ(a.flags, b.flags);
  // Another seed moves the inner strands only.
  p.seed = 1235;
  const StrandSet d = buildStrands(c.mesh, c.rings, p, 6);
  const size_t outerFloats = size_t(16) * a.pointsPerStrand * 3;
  EXPECT_EQ(0, std::memcmp(a.positions.data(), d.positions.data(), outerFloats * sizeof(float)));
  EXPECT_FALSE(sameFloats(a.positions, d.positions));
}

// ringPosition's split of θ, against its definition: j0 = ⌊θ·n/2π⌋ mod n (non-negative), j1 = j0 + 1 mod n,
// f = θ·n/2π − ⌊θ·n/2π⌋, for angles inside [0, 2π), on its ends and outside it.
TEST(RingPosition, IsTheModularSplitOfTheAngleEverywhere) {
  const double twoPi = 2 * kPi;
  std::vector<double> thetas = {0.0, std::nextafter(twoPi, 0.0), twoPi, -1e-12, -0.5, -twoPi, 3 * twoPi + 0.25, 1e-300};
  Rng rng(7);
  for (int k = 0; k < 2000; ++k) thetas.push_back(rng.uniform() * twoPi);
  for (int n : {1, 2, 3, 24, 37}) {
    for (int j = 0; j <= n; ++j) thetas.push_back(twoPi * j / n);  // on the samples themselves
    for (double theta : thetas) {
      const double a = theta / twoPi * n, fl = std::floor(a);
      const int j0 = ((int(fl) % n) + n) % n;
      const RingPosition p = ringPosition(theta, n);
      EXPECT_EQ(p.j0, j0) << "n " << n << " theta " << theta;
      EXPECT_EQ(p.j1, (j0 + 1) % n) << "n " << n << " theta " << theta;
      EXPECT_EQ(p.f, a - fl) << "n " << n << " theta " << theta;
    }
  }
}
