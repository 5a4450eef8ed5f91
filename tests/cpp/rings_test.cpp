// Rings and the medial axis (docs/method.md §4–6): building blocks against closed forms, then buildRings on analytic
// tubes with analytic fields (ring fraction along the centre line), so nothing here depends on the eigen solver.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "hairtubes/rings.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Vec3> circle(int m, double r, double phase = 0, Vec3 c = Vec3::Zero()) {
  std::vector<Vec3> pts;
  for (int i = 0; i < m; ++i) {
    const double a = 2 * kPi * (i + phase) / m;
    pts.push_back(c + Vec3(r * std::cos(a), r * std::sin(a), 0));
  }
  return pts;
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / kPi;
}

// Field = ring fraction k/(along−1) on ring k (the normalized arc length along the centre line for uniform
// rings); extra cap vertices get `capValue`.
Eigen::VectorXd ringFraction(const PolyMesh& m, const tubegen::TubeSpec& s, double capValue = 1) {
  Eigen::VectorXd f = Eigen::VectorXd::Constant(m.vertexCount(), capValue);
  for (int k = 0; k < s.along; ++k)
    for (int i = 0; i < s.around; ++i) f[k * s.around + i] = double(k) / double(s.along - 1);
  return f;
}

std::vector<uint32_t> ringLoop(const tubegen::TubeSpec& s, int k) {
  std::vector<uint32_t> loop;
  for (int i = 0; i < s.around; ++i) loop.push_back(uint32_t(k * s.around + i));
  return loop;
}

TubeField openField(const PolyMesh& m, const tubegen::TubeSpec& s) {
  TubeField f;
  f.tubeClass = TubeClass::OpenBoth;
  f.values = ringFraction(m, s);
  f.endLoop[0] = ringLoop(s, 0);
  f.endLoop[1] = ringLoop(s, s.along - 1);
  return f;
}

// Largest angle between consecutive segments of any outer strand (ring_k[j] over k).
double maxStrandBendDeg(const RingSet& rs) {
  double worst = 0;
  const size_t n = rs.rings[0].points.size();
  for (size_t j = 0; j < n; ++j)
    for (size_t k = 0; k + 2 < rs.rings.size(); ++k) {
      const Vec3 a = rs.rings[k + 1].points[j] - rs.rings[k].points[j];
      const Vec3 b = rs.rings[k + 2].points[j] - rs.rings[k + 1].points[j];
      if (a.norm() > 0 && b.norm() > 0) worst = std::max(worst, angleDeg(a, b));
    }
  return worst;
}

// Rotation about z that best maps ring a's centred points onto ring b's (same index): the per-step twist.
double procrustesStepDeg(const Ring& a, const Ring& b) {
  double cr = 0, dt = 0;
  for (size_t j = 0; j < a.points.size(); ++j) {
    const Vec3 p = a.points[j] - a.centroid, q = b.points[j] - b.centroid;
    cr += p.x() * q.y() - p.y() * q.x();
    dt += p.x() * q.x() + p.y() * q.y();
  }
  return std::atan2(cr, dt) * 180 / kPi;
}

// Every non-degenerate ring's vector area points along the medial tangent.
void expectSameWinding(const RingSet& rs) {
  const size_t N = rs.rings.size();
  for (size_t k = 0; k < N; ++k) {
    if (rs.rings[k].pole || rs.rings[k].flat) continue;
    const Vec3 t = rs.medialAxis[std::min(k + 1, N - 1)] - rs.medialAxis[k == 0 ? 0 : k - 1];
    EXPECT_GT(loopVectorArea(rs.rings[k].points).dot(t), 0) << "ring " << k;
  }
}

void expectOnSurface(const PolyMesh& m, const RingSet& rs) {
  for (const Ring& r : rs.rings) {
    ASSERT_EQ(r.where.size(), r.points.size());
    for (size_t j = 0; j < r.points.size(); ++j) EXPECT_LT((surfacePosition(m, r.where[j]) - r.points[j]).norm(), 1e-10);
  }
}

}  // namespace

// --- building blocks ---

TEST(RingBlocks, ResampleClosedIsUniformInArcLength) {
  const std::vector<Vec3> square = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> r = resampleClosed(square, 8);
  const std::vector<Vec3> want = {Vec3(0, 0, 0), Vec3(.5, 0, 0), Vec3(1, 0, 0), Vec3(1, .5, 0),
                                  Vec3(1, 1, 0), Vec3(.5, 1, 0), Vec3(0, 1, 0), Vec3(0, .5, 0)};
  ASSERT_EQ(r.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_LT((r[i] - want[i]).norm(), 1e-15);
  const std::vector<Vec3> shifted = resampleClosed(square, 4, 0.0625);  // a quarter side along
  EXPECT_LT((shifted[0] - Vec3(0.25, 0, 0)).norm(), 1e-15);
  EXPECT_LT((shifted[3] - Vec3(0, 0.75, 0)).norm(), 1e-15);

  const std::vector<Vec3> c = resampleClosed(circle(360, 1.0), 24, 0.3);
  for (int i = 0; i < 24; ++i)
    EXPECT_NEAR((c[(i + 1) % 24] - c[i]).norm(), 2 * std::sin(kPi / 24), 1e-4);
}

TEST(RingBlocks, FlatRingGoesOutAndBack) {
  const std::vector<Vec3> arc = {Vec3(0, 0, 0), Vec3(0.4, 0, 0), Vec3(1, 0, 0)};
  const std::vector<Vec3> r = resampleOpenAsFlat(arc, 4);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_LT((r[0] - Vec3(0, 0, 0)).norm(), 1e-15);
  EXPECT_LT((r[1] - Vec3(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((r[2] - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((r[3] - Vec3(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT(loopVectorArea(resampleOpenAsFlat({Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(2, 0, 1)}, 24)).norm(), 1e-12);
}

TEST(RingBlocks, VectorAreaOfUnitCircle) {
  const Vec3 a = loopVectorArea(circle(2000, 1.0, 0, Vec3(5, -3, 2)));
  EXPECT_NEAR(a.z(), kPi, 1e-5);
  EXPECT_NEAR(a.x(), 0, 1e-12);
  EXPECT_NEAR(a.y(), 0, 1e-12);
  std::vector<Vec3> rev = circle(2000, 1.0);
  std::reverse(rev.begin(), rev.end());
  EXPECT_NEAR(loopVectorArea(rev).z(), -kPi, 1e-5);
}

TEST(RingBlocks, BestCyclicShiftRecoversIntegerAndFractionalShifts) {
  // A lumpy loop; next[i] = prev[i − 5], so next(i + 5) = prev(i).
  std::vector<Vec3> prev;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * kPi * i / 24;
    prev.emplace_back((1 + 0.3 * std::cos(3 * a)) * std::cos(a), (0.6 + 0.1 * std::sin(2 * a)) * std::sin(a), 0.1 * i);
  }
  std::vector<Vec3> next(24);
  for (int i = 0; i < 24; ++i) next[i] = prev[(i + 24 - 5) % 24];
  EXPECT_NEAR(bestCyclicShift(prev, next), 5.0, 1e-12);
  EXPECT_NEAR(bestCyclicShift(prev, prev), 0.0, 1e-12);
  // Fractional: samples of the same circle offset by 3.25 samples.
  EXPECT_NEAR(bestCyclicShift(circle(64, 1.0), circle(64, 1.0, -3.25)), 3.25, 1e-3);
  EXPECT_NEAR(bestCyclicShift(circle(64, 1.0), circle(64, 1.0, -60.6)), 60.6, 1e-3);
  // Exact when next is piecewise linear between samples: a square sampled at 16 points, shifted by 2.5.
  const std::vector<Vec3> sq = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  EXPECT_NEAR(bestCyclicShift(resampleClosed(sq, 16, 2.5 / 16), resampleClosed(sq, 16, 0)), 2.5, 1e-12);
}

TEST(RingBlocks, AutoRingCount) {
  // The benchmark tube: 4 long, radius 0.3 → 32 rings.
  std::vector<Vec3> straight;
  for (int i = 0; i <= 64; ++i) straight.emplace_back(0, 0, 4.0 * i / 64);
  EXPECT_EQ(autoRingCount(straight, 2 * kPi * 0.3, 15), 32);
  // Short and fat: the floor of 4.
  EXPECT_EQ(autoRingCount({Vec3(0, 0, 0), Vec3(0, 0, 0.1)}, 2.0, 15), 4);
  // A 5-turn ringlet: ≥ 360·5/15 rings so no ring interval turns more than 15°.
  std::vector<Vec3> helix;
  for (int i = 0; i <= 640; ++i) {
    const double t = 2 * kPi * 5 * i / 640.0;
    helix.emplace_back(0.5 * std::cos(t), 0.5 * std::sin(t), 0.05 * t);
  }
  const int n = autoRingCount(helix, 2 * kPi * 0.6, 15);  // turning decides, not length
  EXPECT_GE(n, 118);
  EXPECT_LE(n, 130);
  EXPECT_EQ(autoRingCount(helix, 2 * kPi * 0.1, 0.1), 256);  // clamped
  EXPECT_STREQ(toString(Spacing::Arclength), "arclength");
  EXPECT_STREQ(toString(Spacing::Isovalue), "isovalue");
}

// --- buildRings ---

TEST(BuildRings, CylinderArclengthSpacing) {
  tubegen::TubeSpec s;  // 24 × 96, length 4, radius 0.3
  const PolyMesh m = tubegen::makeTube(s);
  RingParams p;
  const Result<RingSet> r = buildRings(m, openField(m, s), p);
  ASSERT_TRUE(r.ok()) << r.status.message;
  const RingSet& rs = r.value;
  ASSERT_EQ(rs.rings.size(), 32u);
  ASSERT_EQ(rs.medialAxis.size(), 32u);
  for (size_t k = 0; k < 32; ++k) {
    ASSERT_EQ(rs.rings[k].points.size(), 24u);
    EXPECT_NEAR(rs.rings[k].centroid.z(), 4.0 * k / 31, 1e-9) << k;
    EXPECT_NEAR(rs.rings[k].centroid.x(), 0, 1e-9);
    for (const Vec3& q : rs.rings[k].points) EXPECT_NEAR(q.z(), 4.0 * k / 31, 1e-9);
    EXPECT_FALSE(rs.rings[k].pole);
  }
  EXPECT_EQ(rs.rings[0].value, 0);
  EXPECT_EQ(rs.rings[31].value, 1);
  EXPECT_LT(rs.diagnostics.spacingCV, 0.02);
  EXPECT_TRUE(rs.warnings.empty());
  EXPECT_EQ(rs.diagnostics.interpolatedRings, 0);
  EXPECT_EQ(rs.tracedIsolines.size(), 30u);
  expectSameWinding(rs);
  expectOnSurface(m, rs);
  EXPECT_LT(maxStrandBendDeg(rs), 0.5);
  EXPECT_LT(rs.diagnostics.maxTwistDegrees, 0.5);
}

TEST(BuildRings, CylinderIsovalueSpacing) {
  tubegen::TubeSpec s;
  s.along = 40;
  const PolyMesh m = tubegen::makeTube(s);
  RingParams p;
  p.spacing = Spacing::Isovalue;
  p.isolines = 12;
  const Result<RingSet> r = buildRings(m, openField(m, s), p);
  ASSERT_TRUE(r.ok()) << r.status.message;
  ASSERT_EQ(r.value.rings.size(), 12u);
  for (int k = 1; k <= 10; ++k) {
    const double v = (k - 1 + 0.5) / 10;  // (k+½)/(N−2) with k from 0
    EXPECT_NEAR(r.value.rings[k].value, v, 1e-15);
    EXPECT_NEAR(r.value.rings[k].centroid.z(), 4 * v, 1e-9);
  }
  expectSameWinding(r.value);
  EXPECT_LT(maxStrandBendDeg(r.value), 0.5);
}

TEST(BuildRings, MisWoundMeshesGiveStraightStrands) {
  // Phase-shifted rings, flipped faces, triangles, a reversed field: strands stay straight and wound alike.
  for (int variant = 0; variant < 4; ++variant) {
    tubegen::TubeSpec s;
    s.along = 48;
    s.phase = 0.37;
    s.flipWinding = variant % 2 == 1;
    s.faces = variant >= 2 ? tubegen::Faces::Triangles : tubegen::Faces::Quads;
    const PolyMesh m = tubegen::makeTube(s);
    TubeField f = openField(m, s);
    if (variant == 3) {  // root at the top
      f.values = Eigen::VectorXd::Ones(f.values.size()) - f.values;
      std::swap(f.endLoop[0], f.endLoop[1]);
    }
    RingParams p;
    p.isolines = 20;
    p.pointsPerRing = 17;  // not a divisor of the mesh's 24: samples fall between vertices
    const Result<RingSet> r = buildRings(m, f, p);
    ASSERT_TRUE(r.ok()) << r.status.message;
    expectSameWinding(r.value);
    expectOnSurface(m, r.value);
    EXPECT_LT(maxStrandBendDeg(r.value), 0.5) << variant;
    EXPECT_LT(r.value.diagnostics.maxTwistDegrees, 0.5) << variant;
    if (variant == 3) {
      EXPECT_GT(r.value.rings[0].centroid.z(), 3.99);
    }
  }
}

TEST(BuildRings, TwistedTubeTwistsSmoothly) {
  // An elliptic section rotated about the axis by 1.5 rad over the length: a geometric twist of 2.77° per
  // ring at N = 32. The least-squares shift (§6) slides along the ring and takes up part of the rotation, so
  // the rings turn by less than the section does, but smoothly and in the same sense: no zig-zag.
  tubegen::TubeSpec s;
  s.flatten = 0.5;
  PolyMesh m = tubegen::makeTube(s);
  for (int k = 0; k < s.along; ++k) {
    const double a = 1.5 * k / (s.along - 1);
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
    for (int i = 0; i < s.around; ++i) m.positions[k * s.around + i] = rot * m.positions[k * s.around + i];
  }
  const Result<RingSet> r = buildRings(m, openField(m, s), RingParams{});
  ASSERT_TRUE(r.ok()) << r.status.message;
  const RingSet& rs = r.value;
  const double meshStep = 1.5 / 31 * 180 / kPi;
  double prev = procrustesStepDeg(rs.rings[0], rs.rings[1]);
  for (size_t k = 0; k + 1 < rs.rings.size(); ++k) {
    const double step = procrustesStepDeg(rs.rings[k], rs.rings[k + 1]);
    EXPECT_GT(step, 0.2) << k;
    EXPECT_LT(step, meshStep + 0.5) << k;
    EXPECT_NEAR(step, prev, 0.25) << k;  // beyond the mesh's own twist, steps vary smoothly
    prev = step;
  }
  EXPECT_LT(rs.diagnostics.maxTwistDegrees, meshStep + 2.0);
  expectSameWinding(rs);
}

TEST(BuildRings, TwistedRoundTubeMatchesTheMeshTwistWithin2Degrees) {
  // tubegen's twist of a round tube (1 rad: 1.85° per ring at N = 32): the per-step twist of the rings is
  // within 2° of it (a round section carries no twist the alignment could follow, so the rings stay put).
  tubegen::TubeSpec s;
  s.twist = 1.0;
  const PolyMesh m = tubegen::makeTube(s);
  const Result<RingSet> r = buildRings(m, openField(m, s), RingParams{});
  ASSERT_TRUE(r.ok()) << r.status.message;
  const double meshStep = 1.0 / 31 * 180 / kPi;
  for (size_t k = 0; k + 1 < r.value.rings.size(); ++k)
    EXPECT_NEAR(procrustesStepDeg(r.value.rings[k], r.value.rings[k + 1]), meshStep, 2.0) << k;
  // The 24-gon section's corners turn under the samples, so strands wobble radially by up to
  // r(1 − cos(π/24)) ≈ 0.0026 per ring (≈ 1°); that is the mesh's faceting, not an alignment zig-zag.
  EXPECT_LT(maxStrandBendDeg(r.value), 1.5);
}

TEST(BuildRings, VerticesSlidingAlongTheSectionDoNotTwistStrands) {
  // tubegen's twist slides the vertices along an unrotated ellipse: the surface is not twisted, so strands
  // must stay straight whatever the mesh's vertex order does.
  tubegen::TubeSpec s;
  s.twist = 1.5;
  s.flatten = 0.5;
  const PolyMesh m = tubegen::makeTube(s);
  const Result<RingSet> r = buildRings(m, openField(m, s), RingParams{});
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT(r.value.diagnostics.maxTwistDegrees, 0.5);
  EXPECT_LT(maxStrandBendDeg(r.value), 1.5);  // faceting wobble only, as above
}

TEST(BuildRings, BentTaperedTubeArclengthSpacing) {
  tubegen::TubeSpec s;
  s.bend = 2.0;
  s.tipRadius = 0.1;
  s.uneven = true;  // mesh rings dense near the root: the ring index is not the arc length
  const PolyMesh m = tubegen::makeTube(s);
  TubeField f = openField(m, s);
  // A harmonic-like field: increasing along the tube but not proportional to arc length (ring index).
  RingParams p;
  const Result<RingSet> r = buildRings(m, f, p);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_LT(r.value.diagnostics.spacingCV, 0.05);
  expectSameWinding(r.value);
  expectOnSurface(m, r.value);
  p.spacing = Spacing::Isovalue;  // even values bunch where the mesh is coarse: the measured contrast
  const Result<RingSet> iso = buildRings(m, f, p);
  ASSERT_TRUE(iso.ok());
  EXPECT_GT(iso.value.diagnostics.spacingCV, 0.2);
}

TEST(BuildRings, DomeTipEndsAtAPole) {
  tubegen::TubeSpec s;
  s.along = 40;
  s.tipCap = tubegen::Cap::Dome;
  const PolyMesh m = tubegen::makeTube(s);
  TubeField f;
  f.tubeClass = TubeClass::ClosedTip;
  f.openEnd = 0;
  f.values.resize(m.vertexCount());
  const double top = s.length + s.radius;  // the dome's pole
  for (size_t v = 0; v < m.vertexCount(); ++v) f.values[v] = m.positions[v].z() / top;
  f.endLoop[0] = ringLoop(s, 0);
  for (Spacing sp : {Spacing::Arclength, Spacing::Isovalue}) {
    RingParams p;
    p.spacing = sp;
    const Result<RingSet> r = buildRings(m, f, p);
    ASSERT_TRUE(r.ok()) << r.status.message;
    const RingSet& rs = r.value;
    const Ring& last = rs.rings.back();
    EXPECT_TRUE(last.pole);
    for (const Vec3& q : last.points) EXPECT_LT((q - Vec3(0, 0, top)).norm(), 1e-12);
    EXPECT_FALSE(rs.rings[rs.rings.size() - 2].pole);
    EXPECT_FALSE(rs.rings[0].pole);
    expectSameWinding(rs);
    expectOnSurface(m, rs);
    if (sp == Spacing::Arclength) {
      EXPECT_LT(rs.diagnostics.spacingCV, 0.05);
    }
  }
}

TEST(BuildRings, CardGivesFlatRings) {
  const PolyMesh m = tubegen::makeCard(0.5, 3.0, 6, 30, 0.7);
  TubeField f;
  f.tubeClass = TubeClass::Card;
  f.values.resize(m.vertexCount());
  for (size_t v = 0; v < m.vertexCount(); ++v) f.values[v] = double(v / 7) / 30.0;  // row index along the card
  RingParams p;
  p.isolines = 16;
  const Result<RingSet> r = buildRings(m, f, p);
  ASSERT_TRUE(r.ok()) << r.status.message;
  const RingSet& rs = r.value;
  ASSERT_EQ(rs.rings.size(), 16u);
  EXPECT_NEAR(rs.rings[0].value, 0.001, 1e-15);
  EXPECT_NEAR(rs.rings[15].value, 0.999, 1e-15);
  for (const Ring& ring : rs.rings) {
    EXPECT_TRUE(ring.flat);
    EXPECT_LT(loopVectorArea(ring.points).norm(), 1e-12);
    // Out and back across the width: point 0 on one edge, point n/2 on the other, the same edge every ring.
    EXPECT_NEAR(ring.points[0].x(), rs.rings[0].points[0].x(), 1e-12);
    EXPECT_NEAR(std::abs(ring.points[0].x() - ring.points[12].x()), 0.5, 1e-12);
    EXPECT_LT((ring.points[1] - ring.points[23]).norm(), 1e-12);
  }
  expectOnSurface(m, rs);
  EXPECT_LT(maxStrandBendDeg(rs), 10.0);  // the bent card's own curvature per ring ≈ 0.7/15 rad
  EXPECT_LT(rs.diagnostics.spacingCV, 0.02);
}

TEST(BuildRings, OpenEndIsolinesAreDroppedAndInterpolated) {
  // A Fiedler-like field: the boundary loops are not level sets (values vary by ±0.05 around them), so the
  // level sets near each end are open arcs touching the boundary (and the closed ones near them are wavy).
  tubegen::TubeSpec s;
  const PolyMesh m = tubegen::makeTube(s);
  TubeField f = openField(m, s);
  for (int k = 0; k < s.along; ++k)
    for (int i = 0; i < s.around; ++i) {
      const double u = double(k) / (s.along - 1);
      const double near = std::max(0.0, 1 - std::min(u, 1 - u) / 0.08);
      f.values[k * s.around + i] += 0.05 * near * std::cos(2 * kPi * i / s.around);
    }
  for (Spacing sp : {Spacing::Isovalue, Spacing::Arclength}) {
    RingParams p;
    p.spacing = sp;
    const Result<RingSet> r = buildRings(m, f, p);
    ASSERT_TRUE(r.ok()) << r.status.message;
    const RingSet& rs = r.value;
    ASSERT_EQ(rs.rings.size(), 32u);
    EXPECT_GE(rs.diagnostics.droppedOpenIsolines, 2);  // at least one at each end
    EXPECT_EQ(rs.diagnostics.interpolatedRings, rs.diagnostics.droppedOpenIsolines);
    EXPECT_NEAR(rs.rings[0].centroid.z(), 0, 1e-12);  // the boundary loops are the end rings
    EXPECT_NEAR(rs.rings[31].centroid.z(), 4, 1e-12);
    for (size_t k = 0; k + 1 < rs.rings.size(); ++k) EXPECT_LT(rs.rings[k].centroid.z(), rs.rings[k + 1].centroid.z());
    expectSameWinding(rs);
    for (const Ring& ring : rs.rings) EXPECT_GT(loopVectorArea(ring.points).norm(), 0.9 * kPi * 0.09 * 0.95);
    if (sp == Spacing::Arclength) {  // isovalue rings follow the field's wavy level sets and bend strands more
      EXPECT_LT(rs.diagnostics.spacingCV, 0.05);
      EXPECT_LT(maxStrandBendDeg(rs), 5.0);
    }
  }
}

TEST(BuildRings, SeveralLoopsAtOneValueIsAnError) {
  tubegen::TubeSpec a, b;
  a.along = b.along = 20;
  b.origin = Vec3(2, 0, 0);
  const PolyMesh m = tubegen::merge({tubegen::makeTube(a), tubegen::makeTube(b)});
  TubeField f;
  f.tubeClass = TubeClass::Unknown;
  f.values.resize(m.vertexCount());
  for (size_t v = 0; v < m.vertexCount(); ++v) f.values[v] = m.positions[v].z() / 4;
  RingParams p;
  p.spacing = Spacing::Isovalue;
  const Result<RingSet> r = buildRings(m, f, p);
  EXPECT_EQ(r.status.code, StatusCode::UnsupportedTopology);
  EXPECT_NE(r.status.message.find("2 curve"), std::string::npos) << r.status.message;
  p.spacing = Spacing::Arclength;  // the dense path is not defined either: same error after the fallback
  EXPECT_EQ(buildRings(m, f, p).status.code, StatusCode::UnsupportedTopology);

  TubeField branching = f;
  branching.tubeClass = TubeClass::Branching;
  EXPECT_EQ(buildRings(m, branching, p).status.code, StatusCode::UnsupportedTopology);
  RingParams bad;
  bad.pointsPerRing = 2;
  EXPECT_EQ(buildRings(m, f, bad).status.code, StatusCode::InvalidArgument);
  TubeField wrong = f;
  wrong.values.resize(3);
  EXPECT_EQ(buildRings(m, wrong, RingParams{}).status.code, StatusCode::InvalidArgument);
}

TEST(BuildRings, AutoCountForTheBenchmarkTubeAndARinglet) {
  tubegen::TubeSpec s;
  const PolyMesh m = tubegen::makeTube(s);
  RingParams p;
  p.autoIsolines = true;
  const Result<RingSet> r = buildRings(m, openField(m, s), p);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_GE(r.value.rings.size(), 31u);
  EXPECT_LE(r.value.rings.size(), 34u);

  tubegen::TubeSpec ringlet;
  ringlet.ringletTurns = 4;
  ringlet.ringletRadius = 0.4;
  ringlet.length = 12;
  ringlet.radius = 0.1;
  ringlet.around = 12;
  ringlet.along = 400;
  const PolyMesh rm = tubegen::makeTube(ringlet);
  p.denseValues = 128;
  const Result<RingSet> rr = buildRings(rm, openField(rm, ringlet), p);
  ASSERT_TRUE(rr.ok()) << rr.status.message;
  const std::vector<Vec3>& axis = rr.value.medialAxis;
  EXPECT_GE(axis.size(), 80u);
  double worst = 0;
  for (size_t k = 0; k + 2 < axis.size(); ++k) worst = std::max(worst, angleDeg(axis[k + 1] - axis[k], axis[k + 2] - axis[k + 1]));
  EXPECT_LT(worst, 16.0);
  EXPECT_LT(maxStrandBendDeg(rr.value), 45.0);
}

TEST(BuildRings, TimingOnTheBenchmarkTube) {
  tubegen::TubeSpec s;
  s.bend = 1.2;
  s.tipRadius = 0.15;
  s.twist = 0.8;
  const PolyMesh m = tubegen::makeTube(s);
  const TubeField f = openField(m, s);
  const RingParams p;
  Result<RingSet> r = buildRings(m, f, p);
  ASSERT_TRUE(r.ok());
  const auto t0 = std::chrono::steady_clock::now();
  const int runs = 5;
  for (int i = 0; i < runs; ++i) r = buildRings(m, f, p);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / runs;
  std::printf("buildRings 24x96 tube, N=32, n=24, 64 dense values: %.2f ms\n", ms);  // reported, not asserted
  const Result<RingSet> again = buildRings(m, f, p);
  for (size_t k = 0; k < again.value.rings.size(); ++k)
    for (size_t j = 0; j < 24; ++j) EXPECT_EQ(again.value.rings[k].points[j], r.value.rings[k].points[j]);
}
