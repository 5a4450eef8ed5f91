// Genus-1 ring tubes (docs/method.md §3 periodic field, §6 closing alignment): a torus, a trefoil-knot tube and an
// irregular torus groom into closed-loop strands that stay inside, close without a jump or a twist at the
// seam; genus ≥ 2 is still refused with a specific message; det::atan2 matches libm.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hairtubes/detmath.h"
#include "hairtubes/field.h"
#include "hairtubes/pipeline.h"
#include "hairtubes/rings.h"
#include "hairtubes/strands.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

PolyMesh trefoil() {
  tubegen::RingTubeSpec s;
  s.trefoil = true;
  s.R = 1.5;
  s.radius = 0.2;
  s.around = 12;
  s.along = 144;
  return tubegen::makeRingTube(s);
}

PolyMesh irregularTorus() { return tubegen::makeRingTube(tubegen::irregularRingTubeSpec()); }

// Generalized winding number of p with respect to the closed mesh, each face fanned from its vertex average —
// the surface the rings are traced on (isolines.h), so an outer strand's points lie exactly on it.
double windingNumber(const PolyMesh& m, const Vec3& p) {
  double total = 0;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    const Vec3 c = faceCenter(m, f) - p;
    for (size_t i = 0; i < n; ++i) {
      const Vec3 a = c, b = m.positions[v[i]] - p, d = m.positions[v[(i + 1) % n]] - p;
      const double la = a.norm(), lb = b.norm(), ld = d.norm();
      const double num = a.dot(b.cross(d));
      const double den = la * lb * ld + a.dot(b) * ld + b.dot(d) * la + d.dot(a) * lb;
      total += 2 * std::atan2(num, den);
    }
  }
  return total / (4 * 3.14159265358979323846);
}

struct Groomed {
  json stats;
  StrandBuffers buffers;
};

Groomed groom(const PolyMesh& mesh, int hairs = 300, int rings = 24, int upsample = 1) {
  Pipeline p;
  EXPECT_TRUE(p.loadMesh(tubegen::toObj(mesh), "obj").ok());
  GroomParams params;
  params.strands.hairsPerTube = hairs;
  params.strands.upsample = upsample;
  params.rings.isolines = rings;
  params.rings.pointsPerRing = 16;
  EXPECT_TRUE(p.setParams(params).ok());
  EXPECT_TRUE(p.run().ok());
  return {json::parse(p.statsJson()), p.buffers()};
}

void expectClosedLoopsInside(const PolyMesh& mesh, const Groomed& g, int hairs) {
  ASSERT_EQ(g.stats["tubes"].size(), 1u);
  EXPECT_EQ(g.stats["tubes"][0]["status"], "ok") << g.stats["tubes"][0].dump();
  EXPECT_EQ(g.stats["tubes"][0]["class"], "ring");
  const StrandBuffers& b = g.buffers;
  ASSERT_EQ(b.offsets.size(), size_t(hairs) + 1);
  size_t inside = 0, points = 0;
  auto pt = [&](uint32_t i) { return Vec3(b.positions[3 * i], b.positions[3 * i + 1], b.positions[3 * i + 2]); };
  // Ring centroid at each point index: the mean of the outer strands (all n of them when hairs ≥ n).
  const uint32_t P = b.offsets[1] - b.offsets[0];
  std::vector<Vec3> centre(P, Vec3::Zero());
  int outer = 0;
  for (int s = 0; s < hairs; ++s) {
    if (!(b.flags[size_t(s)] & kStrandOuter)) continue;
    ++outer;
    for (uint32_t i = 0; i < P; ++i) centre[i] += pt(b.offsets[size_t(s)] + i);
  }
  for (Vec3& c : centre) c /= double(std::max(1, outer));
  for (int s = 0; s < hairs; ++s) {
    EXPECT_TRUE(b.flags[size_t(s)] & kStrandPeriodic) << "strand " << s;
    const uint32_t a = b.offsets[size_t(s)], e = b.offsets[size_t(s) + 1];
    ASSERT_GE(e - a, 3u);
    double sum = 0, longest = 0;
    for (uint32_t i = a; i + 1 < e; ++i) {
      const double d = (pt(i + 1) - pt(i)).norm();
      sum += d;
      longest = std::max(longest, d);
    }
    const double meanStep = sum / double(e - a - 1);
    const double gap = (pt(a) - pt(e - 1)).norm();
    // The closing segment is one more ring step, not a jump back along the loop.
    EXPECT_LT(gap, 2.0 * meanStep) << "strand " << s;
    EXPECT_LT(gap, 1.5 * longest) << "strand " << s;
    EXPECT_GT(gap, 0.2 * meanStep) << "strand " << s;  // the first point is not repeated at the end
    EXPECT_EQ(b.t[a], 0.0f);
    EXPECT_LT(b.t[e - 1], 1.0f);
    // Inner strands inside (winding number > ½); outer strands on the surface: moved 0.1 % of the way to the
    // ring centroid, they are inside.
    const bool isOuter = b.flags[size_t(s)] & kStrandOuter;
    for (uint32_t i = a; i < e; i += 3) {  // every third point keeps the winding-number test quick
      ++points;
      Vec3 q = pt(i);
      if (isOuter) q += 1e-3 * (centre[i - a] - q);
      const double w = windingNumber(mesh, q);
      if (w > 0.5) ++inside;
    }
  }
  EXPECT_GE(double(inside), 0.99 * double(points)) << inside << " of " << points << " inside";
}

// Correspondence shift (in samples, wrapped to (−n/2, n/2]) from ring a to ring b.
double stepShift(const Ring& a, const Ring& b) {
  const double n = double(a.points.size());
  double s = bestCyclicShift(a.points, b.points);
  if (s > 0.5 * n) s -= n;
  return s;
}

RingSet ringsOf(const PolyMesh& mesh, int count, bool flip = false) {
  const Topology topo = analyzeTopology(mesh);
  Tube tube;
  tube.mesh = mesh;
  const Operators ops = buildOperators(mesh);
  Result<TubeField> f = computeField(tube, topo, ops, FieldParams{});
  EXPECT_TRUE(f.ok()) << f.status.message;
  EXPECT_EQ(f.value.tubeClass, TubeClass::Ring);
  const TubeField o = orientField(f.value, Vec3::Zero(), flip);
  RingParams rp;
  rp.isolines = count;
  rp.pointsPerRing = 16;
  Result<RingSet> r = buildRings(mesh, o, rp);
  EXPECT_TRUE(r.ok()) << r.status.message;
  return r.value;
}

}  // namespace

TEST(DetMath, Atan2MatchesLibm) {
  double worst = 0;
  for (int i = -200; i <= 200; ++i)
    for (int j = -200; j <= 200; ++j) {
      const double y = i * 0.037, x = j * 0.041;
      worst = std::max(worst, std::fabs(det::atan2(y, x) - std::atan2(y, x)));
    }
  for (double a = -3.1; a < 3.1; a += 0.001) {
    const double y = std::sin(a) * 1e-3, x = std::cos(a) * 1e-3;
    worst = std::max(worst, std::fabs(det::atan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(det::atan2(0.0, 1.0), 0.0);
  EXPECT_EQ(det::atan2(1.0, 0.0), 0.5 * det::kPi);
  EXPECT_EQ(det::atan2(0.0, -1.0), det::kPi);
  EXPECT_EQ(det::atan2(-1.0, 0.0), -0.5 * det::kPi);
  EXPECT_NEAR(det::atan2(1.0, 1.0), 0.25 * det::kPi, 1e-16);
  EXPECT_EQ(det::atan2(0.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(det::atan2(std::nan(""), 1.0)));
}

TEST(RingTube, FixturesAreGenusOneWithoutBoundary) {
  for (const PolyMesh& m : {tubegen::makeTorus(1.5, 0.4, 16, 48), trefoil(), irregularTorus()}) {
    const Topology t = analyzeTopology(m);
    EXPECT_TRUE(t.manifold());
    EXPECT_EQ(t.boundaryLoops.size(), 0u);
    EXPECT_EQ(t.genus, 1);
  }
}

TEST(RingTube, PeriodicFieldIsOneLoopPerLevel) {
  const PolyMesh m = tubegen::makeTorus(1.5, 0.4, 16, 48);
  const Topology topo = analyzeTopology(m);
  Tube tube;
  tube.mesh = m;
  Result<TubeField> f = computeField(tube, topo, buildOperators(m), FieldParams{});
  ASSERT_TRUE(f.ok()) << f.status.message;
  EXPECT_EQ(f.value.tubeClass, TubeClass::Ring);
  EXPECT_EQ(f.value.source, "periodic atan2(x2, x1)");
  EXPECT_GE(f.value.values.minCoeff(), 0.0);
  EXPECT_LT(f.value.values.maxCoeff(), 1.0);
  // On the symmetric torus θ is the angle around the centre circle, up to rotation and direction: each ring
  // of 16 mesh vertices has one value (spread only by rounding).
  for (int k = 0; k < 48; ++k) {
    double lo = 2, hi = -1;
    for (int i = 0; i < 16; ++i) {
      lo = std::min(lo, f.value.values[k * 16 + i]);
      hi = std::max(hi, f.value.values[k * 16 + i]);
    }
    if (hi - lo > 0.5) continue;  // the seam passes through this ring of vertices
    EXPECT_LT(hi - lo, 1e-6) << "ring " << k;
  }
  // One closed loop at every periodic level, including around the seam.
  for (double v : {0.0, 0.001, 0.25, 0.5, 0.999}) {
    const std::vector<Isoline> lines = tracePeriodicIsolines(m, f.value.values, v);
    ASSERT_EQ(lines.size(), 1u) << v;
    EXPECT_TRUE(lines[0].closed);
  }
}

TEST(RingTube, TorusGroomsIntoClosedLoops) {
  const PolyMesh m = tubegen::makeTorus(1.5, 0.4, 16, 48);
  expectClosedLoopsInside(m, groom(m, 300, 24), 300);
}

TEST(RingTube, TrefoilGroomsIntoClosedLoops) {
  const PolyMesh m = trefoil();
  expectClosedLoopsInside(m, groom(m, 200, 48), 200);
}

TEST(RingTube, IrregularTorusGroomsIntoClosedLoops) {
  const PolyMesh m = irregularTorus();
  expectClosedLoopsInside(m, groom(m, 200, 24), 200);
}

TEST(RingTube, UpsampledStrandsCloseToo) {
  const PolyMesh m = tubegen::makeTorus(1.5, 0.4, 16, 48);
  const Groomed g = groom(m, 50, 16, 3);
  EXPECT_EQ(g.buffers.offsets[1] - g.buffers.offsets[0], 16u * 3u);  // N·upsample, first point not repeated
  expectClosedLoopsInside(m, g, 50);
}

TEST(RingTube, NoTwistJumpAtTheSeam) {
  for (const PolyMesh& m : {tubegen::makeTorus(1.5, 0.4, 16, 48), trefoil(), irregularTorus()}) {
    const RingSet rs = ringsOf(m, 32);
    ASSERT_TRUE(rs.periodic);
    ASSERT_EQ(rs.rings.size(), 32u);
    const size_t N = rs.rings.size();
    double worstStep = 0;
    for (size_t k = 0; k + 1 < N; ++k) worstStep = std::max(worstStep, std::abs(stepShift(rs.rings[k], rs.rings[k + 1])));
    const double seam = std::abs(stepShift(rs.rings[N - 1], rs.rings[0]));
    // The residual is spread: every step, the seam included, moves the start by well under a sample.
    EXPECT_LT(worstStep, 0.5);
    EXPECT_LT(seam, 0.5);
    EXPECT_LT(seam, worstStep + 0.1);
  }
}

TEST(RingTube, SeamIsNearestTheHintAndFlipReverses) {
  const PolyMesh m = tubegen::makeTorus(1.5, 0.4, 16, 48);
  const RingSet a = ringsOf(m, 24), b = ringsOf(m, 24, true);
  // Same seam ring (the level set nearest the hint, here the origin: all tie, lowest i wins) both ways.
  EXPECT_LT((a.rings[0].centroid - b.rings[0].centroid).norm(), 1e-9);
  // Flipped: ring 1 of one is ring N−1 of the other.
  EXPECT_LT((a.rings[1].centroid - b.rings[23].centroid).norm(), 1e-6);
}

TEST(RingTube, GenusTwoIsRefusedWithAdvice) {
  const PolyMesh m = tubegen::makeTorus(1.5, 0.4, 16, 48);
  Topology topo = analyzeTopology(m);
  topo.genus = 2;  // the message path only: a genus-2 surface has no tube structure for the field
  Tube tube;
  tube.id = 3;
  tube.mesh = m;
  Result<TubeField> f = computeField(tube, topo, buildOperators(m), FieldParams{});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status.code, StatusCode::UnsupportedTopology);
  EXPECT_NE(f.status.message.find("tube 3: closed surface of genus 2"), std::string::npos) << f.status.message;
  EXPECT_NE(f.status.message.find("split it into tubes"), std::string::npos) << f.status.message;
}
