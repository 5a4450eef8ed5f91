// Needles (docs/method.md §2): tubes whose faces are more than 1e5 times longer than wide. Their operator is that of
// the tube shortened along itself; these tests hold its fields to the known answers of straight, capped and bent
// tubes, and the whole groom of the thinnest one to strands that stay on it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/geodesic.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

constexpr double kPi = 3.14159265358979323846;

tubegen::TubeSpec needleSpec(double radius, double length, int around = 16, int along = 12) {
  tubegen::TubeSpec s;
  s.radius = radius;
  s.length = length;
  s.around = around;
  s.along = along;
  return s;
}

// The aspect of one of makeTube's straight quads: its length over its chord, ring spacing / (2r sin(π/n)).
double quadAspect(const tubegen::TubeSpec& s) {
  return (s.length / (s.along - 1)) / (2 * s.radius * std::sin(kPi / s.around));
}

struct RingStats {
  double spread = 0;   // the largest range of the field within one ring of makeTube's vertices
  double minStep = 1;  // the smallest increase of the ring means from one ring to the next (root to tip)
  double fromLinear = 0;  // the largest distance of a ring mean from k / (rings − 1)
};

RingStats ringStats(const Eigen::VectorXd& u, const tubegen::TubeSpec& s) {
  RingStats r;
  std::vector<double> mean(size_t(s.along), 0.0);
  for (int k = 0; k < s.along; ++k) {
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < s.around; ++i) {
      const double v = u[k * s.around + i];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      mean[size_t(k)] += v / s.around;
    }
    r.spread = std::max(r.spread, hi - lo);
  }
  const bool rising = mean.back() > mean.front();
  for (int k = 0; k < s.along; ++k) {
    const double m = rising ? mean[size_t(k)] : 1 - mean[size_t(k)];
    r.fromLinear = std::max(r.fromLinear, std::abs(m - double(k) / (s.along - 1)));
    if (k > 0) r.minStep = std::min(r.minStep, rising ? mean[size_t(k)] - mean[size_t(k - 1)] : mean[size_t(k - 1)] - mean[size_t(k)]);
  }
  return r;
}

Result<TubeField> fieldOfMesh(const PolyMesh& mesh, Operators* out = nullptr) {
  Tube tube;
  tube.mesh = mesh;
  const Topology topo = analyzeTopology(tube.mesh);
  const Operators ops = buildOperators(tube.mesh);
  if (out) *out = ops;
  return computeField(tube, topo, ops, FieldParams{});
}

}  // namespace

// The threshold: the plain operator below it, the shortened one above it, on the same straight 16 × 12 tube.
TEST(Needle, ShortenedOnlyPastTheThreshold) {
  const tubegen::TubeSpec below = needleSpec(1, 4.2e4), above = needleSpec(1, 4.4e5);
  ASSERT_LT(quadAspect(below), 1e5);
  ASSERT_GT(quadAspect(above), 1e5);
  EXPECT_EQ(buildOperators(tubegen::makeTube(below)).needleAspect, 0);
  const Operators ops = buildOperators(tubegen::makeTube(above));
  EXPECT_NEAR(ops.needleAspect, quadAspect(above), 1e-9 * quadAspect(above));  // every quad alike
  EXPECT_EQ(ops.needleFaceAspect, 100);
  // Still an operator: symmetric, zero row sums, the mass a partition of 1.
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(ops.L.rows());
  EXPECT_LT((ops.L * ones).cwiseAbs().maxCoeff(), 1e-9 * ops.L.diagonal().maxCoeff());
  EXPECT_LT(Eigen::MatrixXd(ops.L - Eigen::SparseMatrix<double>(ops.L.transpose())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(ops.mass.sum(), 1, 1e-12);
  // Just below it the plain operator is still accurate: the harmonic field is k/11 on ring k to 1e-6.
  const Result<TubeField> f = fieldOfMesh(tubegen::makeTube(below));
  ASSERT_TRUE(f.ok()) << f.status.message;
  EXPECT_TRUE(f.value.warnings.empty());
  EXPECT_LT(ringStats(f.value.values, below).fromLinear, 1e-6);
}

// The corpus tube (r 1e-9, length 1e6: quads 2.3e14 times longer than wide). Without shortening its harmonic solve
// is singular; shortened, the harmonic field is exactly linear along it, as on any straight tube.
TEST(Needle, StraightNeedleGetsTheLinearHarmonicField) {
  for (bool triangles : {false, true}) {
    tubegen::TubeSpec s = needleSpec(1e-9, 1e6);
    if (triangles) s.faces = tubegen::Faces::Triangles;
    Operators ops;
    const Result<TubeField> f = fieldOfMesh(tubegen::makeTube(s), &ops);
    ASSERT_TRUE(f.ok()) << f.status.message;
    EXPECT_GT(ops.needleAspect, 1e14);
    EXPECT_EQ(f.value.source, "harmonic");
    EXPECT_EQ(f.value.tubeClass, TubeClass::OpenBoth);
    const RingStats r = ringStats(f.value.values, s);
    EXPECT_LT(r.spread, 1e-12) << (triangles ? "triangles" : "quads");
    EXPECT_LT(r.fromLinear, 1e-9) << (triangles ? "triangles" : "quads");
    ASSERT_EQ(f.value.warnings.size(), 1u);
    // A quad's aspect is its length over its width; a triangle's (longest edge² / area) twice that.
    const std::string expected = triangles ? "4.7e14" : "2.3e14";
    EXPECT_NE(f.value.warnings[0].find("tube 0: a needle: its faces are " + expected + " times longer than wide"),
              std::string::npos)
        << f.value.warnings[0];
  }
}

// A closed tip has no loops to pin: the eigen path. The Fiedler vector of the shortened needle runs along it
// (constant on every ring, rising root to tip), and its constant mode is 0 (the eigen solve converged).
TEST(Needle, ClosedTipNeedleUsesTheFiedlerVector) {
  for (tubegen::Cap cap : {tubegen::Cap::Dome, tubegen::Cap::Fan}) {
    tubegen::TubeSpec s = needleSpec(1e-9, 1e6);
    s.tipCap = cap;
    const Result<TubeField> f = fieldOfMesh(tubegen::makeTube(s));
    ASSERT_TRUE(f.ok()) << f.status.message;
    EXPECT_EQ(f.value.tubeClass, TubeClass::ClosedTip);
    EXPECT_EQ(f.value.chosen, 1);
    ASSERT_GE(f.value.eigenvalues.size(), 2u);
    EXPECT_LT(std::abs(f.value.eigenvalues[0]), 1e-8 * f.value.eigenvalues[1]);
    const RingStats r = ringStats(f.value.values, s);
    EXPECT_LT(r.spread, 1e-9);
    EXPECT_GT(r.minStep, 0.01);
  }
  // Few rings, many around (the shortened tube must still be longer than wide for x1 to run along it).
  tubegen::TubeSpec s = needleSpec(1e-9, 1e6, 64, 3);
  s.tipCap = tubegen::Cap::Fan;
  const Result<TubeField> f = fieldOfMesh(tubegen::makeTube(s));
  ASSERT_TRUE(f.ok()) << f.status.message;
  EXPECT_EQ(f.value.tubeClass, TubeClass::ClosedTip);
  EXPECT_EQ(f.value.chosen, 1);
  EXPECT_LT(ringStats(f.value.values, s).spread, 1e-9);
}

// Each face is shortened along its own length, so a bent needle is as good as a straight one: no global axis.
// (Its vertices, up to 1e6 from the origin, hold its 1e-9 cross-section only to about 1e-10: the spread.)
TEST(Needle, BentNeedleKeepsCrossSectionsAsLevelSets) {
  for (double bend : {0.3, 1.5, 3.0}) {
    tubegen::TubeSpec s = needleSpec(1e-9, 1e6, 16, 40);
    s.bend = bend;
    const Result<TubeField> f = fieldOfMesh(tubegen::makeTube(s));
    ASSERT_TRUE(f.ok()) << "bend " << bend << ": " << f.status.message;
    EXPECT_EQ(f.value.source, "harmonic");
    const RingStats r = ringStats(f.value.values, s);
    EXPECT_LT(r.spread, 1e-3) << "bend " << bend;
    EXPECT_GT(r.minStep, 0.02) << "bend " << bend;  // 1/39 = 0.0256 when evenly spaced
  }
}

// The whole groom of the corpus tube: hair on it, every strand from the root ring to the tip ring, within its
// radius of the axis (float32 holds x, y ≈ 1e-9 well; z to 1e6 to 0.06), the roots spread over its cross-section.
TEST(Needle, PipelineGroomsTheThinTube) {
  const tubegen::TubeSpec s = needleSpec(1e-9, 1e6);
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(tubegen::makeTube(s)).ok());
  ASSERT_TRUE(p.run().ok());
  const nlohmann::json stats = nlohmann::json::parse(p.statsJson());
  ASSERT_EQ(stats["totals"]["groomed"], 1) << stats["tubes"].dump();
  EXPECT_EQ(stats["frame"]["scale"], 1.0);
  const nlohmann::json& tube = stats["tubes"][0];
  EXPECT_EQ(tube["field"], "harmonic");
  bool warned = false;
  for (const auto& w : tube["warnings"]) warned = warned || w.get<std::string>().find("a needle") != std::string::npos;
  EXPECT_TRUE(warned) << tube["warnings"].dump();

  const StrandBuffers& b = p.buffers();
  ASSERT_GT(b.offsets.size(), 1000u);
  // The ends tie in width, so the root is the end the tie rule picks (§3); every strand runs from that end.
  const double rootZ = b.positions[3 * size_t(b.offsets[0]) + 2] < 0.5e6 ? 0 : 1e6, sign = rootZ == 0 ? 1 : -1;
  double rootLo[2] = {INFINITY, INFINITY}, rootHi[2] = {-INFINITY, -INFINITY}, farthest = 0;
  for (size_t k = 0; k + 1 < b.offsets.size(); ++k) {
    const size_t first = b.offsets[k], last = b.offsets[k + 1] - 1;
    const float* root = &b.positions[3 * first];
    const float* tip = &b.positions[3 * last];
    EXPECT_LT(std::abs(root[2] - rootZ), 1.0) << "strand " << k;
    EXPECT_LT(std::abs(tip[2] - (1e6 - rootZ)), 1.0) << "strand " << k;
    for (int a = 0; a < 2; ++a) {
      rootLo[a] = std::min(rootLo[a], double(root[a]));
      rootHi[a] = std::max(rootHi[a], double(root[a]));
    }
    for (size_t i = first; i <= last; ++i) {
      farthest = std::max(farthest, std::hypot(double(b.positions[3 * i]), double(b.positions[3 * i + 1])));
      if (i > first) {
        ASSERT_GE(sign * (b.positions[3 * i + 2] - b.positions[3 * i - 1]), 0) << "strand " << k << " turns back";
      }
    }
  }
  EXPECT_LT(farthest, 1.05e-9);
  EXPECT_GT(rootHi[0] - rootLo[0], 1.5e-9);  // the roots cover the 2e-9 cross-section
  EXPECT_GT(rootHi[1] - rootLo[1], 1.5e-9);
}

// The heat geodesic measures the mesh as it is; on a needle's shortened operator it would mix two metrics, so it
// says it is not computed rather than return a distance.
TEST(Needle, NoGeodesicOnANeedle) {
  const PolyMesh m = tubegen::makeTube(needleSpec(1e-9, 1e6));
  const Topology topo = analyzeTopology(m);
  const Result<Eigen::VectorXd> g = heatGeodesic(m, buildOperators(m), topo.boundaryLoops[0]);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status.message.find("not computed on a needle"), std::string::npos) << g.status.message;
}
