// Tests of the heat-method geodesic distance (docs/method.md §12) against known distances.
//
// Accuracy measured when these tests were written (native, λ = 1.5 as the pipeline uses):
//   cylinder r 0.5, l 4, 32×64 quads / triangles / hexagons   max |φ − z| 2.3e-13·l / 9.6e-14·l / 6.3e-13·l
//     (exact up to rounding: the heat depends on z alone and every face's gradient is axial)
//   the same cylinder, mixed faces                             max |φ − z| 6.5e-4·l
//   40×20 unit grid from its x = 0 edge, quads / triangles     max |φ − x| 1.4e-12 / 0.13 (0.3 % of 40)
//   40×40 triangulated grid, point source at the centre        max relative error 5.5 % (distance ≥ 5)
//   domed tips: pole distance vs length + chord meridian       0.06 % (one dome), 0.27 % (two)
// Not tested, for the record: from a point source on a *quad* grid the λ = 1.5 heat kernel is anisotropic and
// φ runs up to 33 % short along the grid axes (triangles: 5.5 %). The tubes' sources are end loops, where it
// does not arise; on bent, tapered, twisted 24×96 tubes φ is within 0.08–0.2 (max, 2–5 % of the length) and
// 0.02–0.08 (mean) of a Richardson-extrapolated 8× finer triangle reference, closer than the triangulated tube.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/geodesic.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/mesh.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

constexpr double kLambda = 1.5;  // the pipeline's default (docs/method.md §2)

// Vertices whose coordinate `axis` equals `value` (to 1e-12).
std::vector<uint32_t> verticesAt(const PolyMesh& m, int axis, double value) {
  std::vector<uint32_t> out;
  for (uint32_t v = 0; v < m.vertexCount(); ++v)
    if (std::abs(m.positions[v][axis] - value) < 1e-12) out.push_back(v);
  return out;
}

Eigen::VectorXd mustGeodesic(const PolyMesh& m, const std::vector<uint32_t>& sources) {
  const Result<Eigen::VectorXd> r = heatGeodesic(m, buildOperators(m, kLambda), sources);
  EXPECT_TRUE(r.ok()) << r.status.message;
  return r.value;
}

// max_v |φ_v − x_v[axis]|
double maxAxisError(const PolyMesh& m, const Eigen::VectorXd& phi, int axis) {
  double e = 0;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) e = std::max(e, std::abs(phi[v] - m.positions[v][axis]));
  return e;
}

double maxAbsOn(const Eigen::VectorXd& phi, const std::vector<uint32_t>& vs) {
  double e = 0;
  for (uint32_t v : vs) e = std::max(e, std::abs(phi[v]));
  return e;
}

// Mean φ over ring k of a makeTube/makeCylinder mesh (ring k holds vertices k·around … k·around + around − 1).
double ringMean(const Eigen::VectorXd& phi, int k, int around) {
  return phi.segment(Eigen::Index(k) * around, around).mean();
}

std::vector<uint32_t> ring(int k, int around) {
  std::vector<uint32_t> out;
  for (int i = 0; i < around; ++i) out.push_back(uint32_t(k * around + i));
  return out;
}

tubegen::TubeSpec cylinderSpec(tubegen::Faces faces) {
  tubegen::TubeSpec s;  // the same tube as makeCylinder(0.5, 4, 32, 64)
  s.around = 32;
  s.along = 65;
  s.length = 4;
  s.radius = 0.5;
  s.faces = faces;
  return s;
}

// A bent, tapered, twisted, flattened lock: before the heat step checked positivity, its λ = 1.5 heat went
// negative from ring 44 on and φ was off by 0.63 (17 % of its length).
tubegen::TubeSpec twistedLock(tubegen::Faces faces) {
  tubegen::TubeSpec s;
  s.around = 24;
  s.along = 96;
  s.length = 4;
  s.radius = 0.3;
  s.tipRadius = 0.15;
  s.bend = 1.5;
  s.twist = 0.6;
  s.flatten = 0.6;
  s.faces = faces;
  return s;
}

Tube onlyTube(const PolyMesh& m) {
  const Result<CleanMesh> clean = cleanMesh(m);
  EXPECT_TRUE(clean.ok()) << clean.status.message;
  std::vector<Tube> tubes = splitTubes(clean.value);
  EXPECT_EQ(tubes.size(), 1u);
  return tubes.empty() ? Tube{} : tubes.front();
}

}  // namespace

// --- cylinder: φ is the distance along the axis ---------------------------------------------------------------

TEST(GeodesicCylinder, QuadsGiveAxialDistance) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 4, 32, 64);
  const Eigen::VectorXd phi = mustGeodesic(m, verticesAt(m, 2, 0.0));
  // Required: 2 % of l; measured 2.3e-13·l (exact up to rounding, see the top of this file).
  EXPECT_LE(maxAxisError(m, phi, 2), 1e-9 * 4);
}

TEST(GeodesicCylinder, TrianglesGiveAxialDistance) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 4, 32, 64, /*triangles=*/true);
  const Eigen::VectorXd phi = mustGeodesic(m, verticesAt(m, 2, 0.0));
  EXPECT_LE(maxAxisError(m, phi, 2), 1e-9 * 4);  // measured 9.6e-14·l
}

TEST(GeodesicCylinder, HexagonsAndMixedFacesGiveAxialDistance) {
  const PolyMesh hex = tubegen::makeTube(cylinderSpec(tubegen::Faces::NGons));
  EXPECT_LE(maxAxisError(hex, mustGeodesic(hex, verticesAt(hex, 2, 0.0)), 2), 1e-9 * 4);  // measured 6.3e-13·l
  const PolyMesh mixed = tubegen::makeTube(cylinderSpec(tubegen::Faces::Mixed));
  EXPECT_LE(maxAxisError(mixed, mustGeodesic(mixed, verticesAt(mixed, 2, 0.0)), 2), 0.005 * 4);  // 6.5e-4·l
}

TEST(GeodesicCylinder, ZeroOnSourcesAndIncreasingAlongTheAxis) {
  const int around = 32, along = 64;
  const PolyMesh m = tubegen::makeCylinder(0.5, 4, around, along);
  const std::vector<uint32_t> sources = ring(0, around);
  const Eigen::VectorXd phi = mustGeodesic(m, sources);
  EXPECT_LE(maxAbsOn(phi, sources), 1e-9);
  for (int k = 1; k <= along; ++k) {
    const Eigen::VectorXd r = phi.segment(Eigen::Index(k) * around, around);
    EXPECT_GT(r.minCoeff(), phi.segment(Eigen::Index(k - 1) * around, around).maxCoeff()) << "ring " << k;
  }
}

// --- flat grid --------------------------------------------------------------------------------------------------

TEST(GeodesicGrid, FromOneEdgeIsX) {
  const PolyMesh m = tubegen::makeGrid(40, 20);
  const std::vector<uint32_t> sources = verticesAt(m, 0, 0.0);
  const Eigen::VectorXd phi = mustGeodesic(m, sources);
  EXPECT_LE(maxAxisError(m, phi, 0), 1e-9 * 40);  // measured 1.4e-12
  EXPECT_LE(maxAbsOn(phi, sources), 1e-9);
}

TEST(GeodesicGrid, TriangulatedFromOneEdgeIsX) {
  const PolyMesh m = tubegen::makeGrid(40, 20, 1.0, /*triangles=*/true);
  const Eigen::VectorXd phi = mustGeodesic(m, verticesAt(m, 0, 0.0));
  // The diagonals break the symmetry near the y boundaries: measured 0.13 (0.3 % of 40).
  EXPECT_LE(maxAxisError(m, phi, 0), 0.01 * 40);
}

TEST(GeodesicGrid, PointSourceOnTrianglesIsEuclideanDistance) {
  const PolyMesh m = tubegen::makeGrid(40, 40, 1.0, /*triangles=*/true);
  const uint32_t centre = 20 * 41 + 20;
  const Eigen::VectorXd phi = mustGeodesic(m, {centre});
  EXPECT_EQ(phi[centre], 0.0);  // a single source is exactly 0 after the shift
  double worst = 0;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    const double d = (m.positions[v] - m.positions[centre]).norm();
    if (d >= 5) worst = std::max(worst, std::abs(phi[v] - d) / d);
  }
  EXPECT_LE(worst, 0.07);  // measured 5.5 %
}

// --- tubes ------------------------------------------------------------------------------------------------------

TEST(GeodesicTube, ClosedTipIncreasesTowardTheTipFromTheRootLoop) {
  tubegen::TubeSpec s;
  s.around = 24;
  s.along = 48;
  s.length = 3;
  s.radius = 0.3;
  s.tipCap = tubegen::Cap::Dome;
  const Tube tube = onlyTube(tubegen::makeTube(s));
  const Topology topo = analyzeTopology(tube.mesh);
  ASSERT_EQ(topo.boundaryLoops.size(), 1u);
  const Operators ops = buildOperators(tube.mesh, kLambda);
  const Result<TubeField> field = computeField(tube, topo, ops, FieldParams{});
  ASSERT_TRUE(field.ok()) << field.status.message;
  const TubeField oriented = orientField(field.value, Vec3::Zero(), false);

  const Result<Eigen::VectorXd> r = geodesicFromRoot(tube.mesh, topo, ops, oriented.values);
  ASSERT_TRUE(r.ok()) << r.status.message;
  const Eigen::VectorXd& phi = r.value;
  EXPECT_LE(maxAbsOn(phi, topo.boundaryLoops[0]), 1e-9);

  // Increasing with height (the tube runs up z from its open root), the dome's pole farthest. The pole is
  // the length plus the dome's meridian: 5 chords of a quarter circle, 10 r sin(π/20) ≈ 1.564 r.
  std::vector<uint32_t> byHeight(tube.mesh.vertexCount());
  for (uint32_t v = 0; v < byHeight.size(); ++v) byHeight[v] = v;
  std::sort(byHeight.begin(), byHeight.end(),
            [&](uint32_t a, uint32_t b) { return tube.mesh.positions[a].z() < tube.mesh.positions[b].z(); });
  for (size_t i = 1; i < byHeight.size(); ++i) {
    const uint32_t lo = byHeight[i - 1], hi = byHeight[i];
    if (tube.mesh.positions[hi].z() - tube.mesh.positions[lo].z() > 1e-9) {
      EXPECT_LT(phi[lo], phi[hi]);
    }
  }
  const double pole = phi[byHeight.back()];
  const double expected = 3 + 10 * 0.3 * std::sin(3.14159265358979323846 / 20);
  EXPECT_EQ(phi.maxCoeff(), pole);
  EXPECT_NEAR(pole, expected, 0.005 * expected);  // measured 0.06 %
}

TEST(GeodesicTube, TwistedTaperedLockQuadsAgreeWithTriangles) {
  // The same vertices as quads and as triangles: two discretizations of one distance. Measured max
  // difference 0.097 (2.6 % of the length; each is within 0.11 / 0.16 of an extrapolated fine-mesh reference),
  // tip-ring means 0.077 apart; before the positivity check the difference was 0.78.
  const PolyMesh quads = tubegen::makeTube(twistedLock(tubegen::Faces::Quads));
  const PolyMesh tris = tubegen::makeTube(twistedLock(tubegen::Faces::Triangles));
  const std::vector<uint32_t> root = ring(0, 24);
  const Eigen::VectorXd a = mustGeodesic(quads, root), b = mustGeodesic(tris, root);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 0.2);
  EXPECT_GE(a.minCoeff(), -1e-9);
  for (int k = 1; k < 96; ++k) EXPECT_GT(ringMean(a, k, 24), ringMean(a, k - 1, 24)) << "ring " << k;
  EXPECT_NEAR(ringMean(a, 95, 24), ringMean(b, 95, 24), 0.15);
}

// --- the root choice --------------------------------------------------------------------------------------------

TEST(GeodesicFromRoot, StartsAtTheLoopWithTheLowestMeanField) {
  const int around = 16, along = 32;
  const PolyMesh m = tubegen::makeCylinder(0.5, 2, around, along);
  const Topology topo = analyzeTopology(m);
  ASSERT_EQ(topo.boundaryLoops.size(), 2u);
  Eigen::VectorXd field(m.vertexCount());
  for (uint32_t v = 0; v < m.vertexCount(); ++v) field[v] = 1 - m.positions[v].z() / 2;  // root at z = 2
  const Result<Eigen::VectorXd> r = geodesicFromRoot(m, topo, buildOperators(m, kLambda), field);
  ASSERT_TRUE(r.ok()) << r.status.message;
  for (uint32_t v = 0; v < m.vertexCount(); ++v) EXPECT_NEAR(r.value[v], 2 - m.positions[v].z(), 1e-9);
}

TEST(GeodesicFromRoot, ClosedTubeStartsAtTheLowestVertex) {
  tubegen::TubeSpec s;
  s.around = 16;
  s.along = 24;
  s.length = 2;
  s.radius = 0.25;
  s.rootCap = tubegen::Cap::Dome;
  s.tipCap = tubegen::Cap::Dome;
  const PolyMesh m = tubegen::makeTube(s);
  const Topology topo = analyzeTopology(m);
  ASSERT_TRUE(topo.boundaryLoops.empty());
  Eigen::VectorXd field(m.vertexCount());
  for (uint32_t v = 0; v < m.vertexCount(); ++v) field[v] = m.positions[v].z();
  Eigen::Index rootPole = 0, tipPole = 0;
  field.minCoeff(&rootPole);
  field.maxCoeff(&tipPole);

  const Result<Eigen::VectorXd> r = geodesicFromRoot(m, topo, buildOperators(m, kLambda), field);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_EQ(r.value[rootPole], 0.0);
  // Two dome meridians (5 chords each) and the length: measured 0.27 % short.
  const double expected = 2 + 2 * 10 * 0.25 * std::sin(3.14159265358979323846 / 20);
  EXPECT_NEAR(r.value[tipPole], expected, 0.01 * expected);
  EXPECT_EQ(r.value.maxCoeff(), r.value[tipPole]);
}

TEST(GeodesicFromRoot, RejectsAFieldOfTheWrongSize) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 2, 8, 8);
  const Eigen::VectorXd shortField = Eigen::VectorXd::Zero(Eigen::Index(m.vertexCount()) - 1);
  const Result<Eigen::VectorXd> r = geodesicFromRoot(m, analyzeTopology(m), buildOperators(m, kLambda), shortField);
  EXPECT_EQ(r.status.code, StatusCode::InvalidArgument);
  Eigen::VectorXd nanField = Eigen::VectorXd::Zero(Eigen::Index(m.vertexCount()));
  nanField[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(geodesicFromRoot(m, analyzeTopology(m), buildOperators(m, kLambda), nanField).status.code,
            StatusCode::InvalidArgument);
}

// --- errors are statuses ----------------------------------------------------------------------------------------

TEST(GeodesicErrors, BadSourcesAreInvalidArguments) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 2, 8, 8);
  const Operators ops = buildOperators(m, kLambda);
  const Result<Eigen::VectorXd> none = heatGeodesic(m, ops, {});
  EXPECT_EQ(none.status.code, StatusCode::InvalidArgument);
  EXPECT_NE(none.status.message.find("no source"), std::string::npos) << none.status.message;
  const Result<Eigen::VectorXd> past = heatGeodesic(m, ops, {0, uint32_t(m.vertexCount())});
  EXPECT_EQ(past.status.code, StatusCode::InvalidArgument);
  EXPECT_NE(past.status.message.find("out of range"), std::string::npos) << past.status.message;
}

TEST(GeodesicErrors, OperatorsOfAnotherMeshAreRejected) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 2, 8, 8);
  const Operators other = buildOperators(tubegen::makeCylinder(0.5, 2, 8, 9), kLambda);
  EXPECT_EQ(heatGeodesic(m, other, {0}).status.code, StatusCode::InvalidArgument);
}

TEST(GeodesicErrors, AComponentWithoutASourceIsRejected) {
  const PolyMesh two = tubegen::merge({tubegen::makeCylinder(0.5, 2, 8, 8), tubegen::makeCylinder(0.5, 2, 8, 8)});
  const Operators ops = buildOperators(two, kLambda);
  const Result<Eigen::VectorXd> r = heatGeodesic(two, ops, {0});
  EXPECT_EQ(r.status.code, StatusCode::InvalidArgument);
  EXPECT_NE(r.status.message.find("not connected"), std::string::npos) << r.status.message;
  // One source in each component is fine: each is pinned and shifted on its own.
  const uint32_t second = uint32_t(two.vertexCount() / 2);
  const Result<Eigen::VectorXd> both = heatGeodesic(two, ops, {0, second});
  ASSERT_TRUE(both.ok()) << both.status.message;
  EXPECT_EQ(both.value[0], 0.0);
  EXPECT_EQ(both.value[second], 0.0);
}

TEST(GeodesicErrors, FactorizationFailureIsSolverFailed) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 2, 8, 8);
  Operators broken = buildOperators(m, kLambda);
  broken.L.coeffRef(3, 3) = std::numeric_limits<double>::quiet_NaN();
  const Result<Eigen::VectorXd> r = heatGeodesic(m, broken, {0});
  EXPECT_EQ(r.status.code, StatusCode::SolverFailed) << r.status.message;
}

// --- determinism and invariance ---------------------------------------------------------------------------------

TEST(GeodesicDeterminism, TwoRunsGiveIdenticalBytes) {
  const PolyMesh m = tubegen::makeTube(twistedLock(tubegen::Faces::Quads));
  const Operators ops = buildOperators(m, kLambda);
  const Result<Eigen::VectorXd> a = heatGeodesic(m, ops, ring(0, 24)), b = heatGeodesic(m, ops, ring(0, 24));
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a.value.size(), b.value.size());
  EXPECT_EQ(std::memcmp(a.value.data(), b.value.data(), sizeof(double) * size_t(a.value.size())), 0);
}

TEST(GeodesicDeterminism, SourceOrderAndRepeatsDoNotMatter) {
  const PolyMesh m = tubegen::makeTube(twistedLock(tubegen::Faces::Quads));
  const Operators ops = buildOperators(m, kLambda);
  std::vector<uint32_t> shuffled = ring(0, 24);
  std::reverse(shuffled.begin(), shuffled.end());
  shuffled.push_back(shuffled.front());
  const Result<Eigen::VectorXd> a = heatGeodesic(m, ops, ring(0, 24)), b = heatGeodesic(m, ops, shuffled);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(std::memcmp(a.value.data(), b.value.data(), sizeof(double) * size_t(a.value.size())), 0);
}

TEST(GeodesicInvariance, ScalesWithTheMeshAndIgnoresRigidMotion) {
  const PolyMesh m = tubegen::makeTube(twistedLock(tubegen::Faces::Quads));
  const Eigen::VectorXd phi = mustGeodesic(m, ring(0, 24));
  PolyMesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = 3.0 * (R * p) + Vec3(5, -2, 1);
  const Eigen::VectorXd movedPhi = mustGeodesic(moved, ring(0, 24));
  EXPECT_LE((movedPhi - 3.0 * phi).cwiseAbs().maxCoeff(), 1e-9 * movedPhi.maxCoeff());
}
