// The groom frame (frame.h): a mesh far from the origin or of an extreme size grooms as its ordinary copy does,
// and every ordinary mesh keeps the identity frame (so its strands are what they were before the frame).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "hairtubes/frame.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

tubegen::TubeSpec bentTube() {
  tubegen::TubeSpec s;
  s.around = 16;
  s.along = 40;
  s.length = 4;
  s.radius = 0.3;
  s.tipRadius = 0.2;
  s.bend = 0.8;
  return s;
}

GroomParams smallParams() {
  GroomParams p;
  p.strands.hairsPerTube = 300;
  p.rings.isolines = 16;
  p.rings.pointsPerRing = 16;
  p.style.frizz.amplitude = 0.2;  // the style stage works in the frame too
  p.style.clump.count = 12;
  p.style.clump.strength = 0.5;
  return p;
}

PolyMesh transformed(PolyMesh mesh, double scale, const Vec3& offset) {
  for (Vec3& p : mesh.positions) p = p * scale + offset;
  return mesh;
}

struct Groom {
  GroomFrame frame;
  StrandBuffers buffers;
  size_t strands = 0;
};

Groom groom(const PolyMesh& mesh) {
  Pipeline p;
  EXPECT_TRUE(p.loadPolyMesh(mesh).ok());
  EXPECT_TRUE(p.setParams(smallParams()).ok());
  EXPECT_TRUE(p.run().ok());
  const json s = json::parse(p.statsJson());
  Groom g;
  g.frame.origin = Vec3(s["frame"]["origin"][0], s["frame"]["origin"][1], s["frame"]["origin"][2]);
  g.frame.scale = s["frame"]["scale"];
  g.buffers = p.buffers();
  g.strands = s["totals"]["strands"];
  return g;
}

// Largest distance between point i of a and point i of b mapped by (b − shift) / factor, in double.
double largestDifference(const std::vector<float>& a, const std::vector<float>& b, const Vec3& shift, double factor) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i + 2 < std::min(a.size(), b.size()); i += 3) {
    const Vec3 pa(a[i], a[i + 1], a[i + 2]);
    const Vec3 pb = (Vec3(b[i], b[i + 1], b[i + 2]) - shift) / factor;
    worst = std::max(worst, (pa - pb).norm());
  }
  return worst;
}

// Bounding-box diagonal of the points (float32 triples).
double spread(const std::vector<float>& p) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t i = 0; i + 2 < p.size(); i += 3) {
    const Vec3 x(p[i], p[i + 1], p[i + 2]);
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return (hi - lo).norm();
}

bool isPowerOfTwo(double x) {
  int e = 0;
  return x > 0 && std::frexp(x, &e) == 0.5;
}

}  // namespace

TEST(GroomFrame, IsTheIdentityForOrdinaryMeshes) {
  const PolyMesh tube = tubegen::makeTube(bentTube());
  EXPECT_TRUE(chooseGroomFrame(tube.positions).identity());
  // 30 units away from a tube about 4 across: within 16 sizes, float32 keeps it to ~1e-6 of its size.
  EXPECT_TRUE(chooseGroomFrame(transformed(tube, 1, Vec3(30, -20, 10)).positions).identity());
  EXPECT_TRUE(chooseGroomFrame(transformed(tube, 1e-5, Vec3::Zero()).positions).identity());  // 4e-5 across
  EXPECT_TRUE(chooseGroomFrame(transformed(tube, 1e5, Vec3::Zero()).positions).identity());
  EXPECT_TRUE(chooseGroomFrame({}).identity());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(chooseGroomFrame({Vec3(nan, 0, 0), Vec3(1e300, nan, 0)}).identity());
  EXPECT_TRUE(chooseGroomFrame({Vec3(5e9, 5e9, 5e9), Vec3(5e9, 5e9, 5e9)}).identity());  // one point: nothing to move
}

TEST(GroomFrame, AFarMeshIsCentredOnItsBoundingBox) {
  const std::vector<Vec3> p = {Vec3(1e9, 2e9, -3e9), Vec3(1e9 + 2, 2e9 + 4, -3e9 + 1), Vec3(1e9 + 1, 2e9, -3e9)};
  const GroomFrame f = chooseGroomFrame(p);
  EXPECT_EQ(f.scale, 1);
  EXPECT_EQ(f.origin, Vec3(1e9 + 1, 2e9 + 2, -3e9 + 0.5));
  std::vector<Vec3> moved = p;
  moveIntoFrame(f, moved);
  EXPECT_EQ(moved[0], Vec3(-1, -2, -0.5));
  EXPECT_EQ(moved[1], Vec3(1, 2, 0.5));
}

TEST(GroomFrame, AnExtremeSizeGetsAPowerOfTwoScaleAndAFrameOfSizeOneToTwo) {
  for (double factor : {std::ldexp(1.0, 664), std::ldexp(1.0, -664), 1e200, 1e-150, 3e7}) {
    const PolyMesh tube = transformed(tubegen::makeTube(bentTube()), factor, Vec3::Zero());
    const GroomFrame f = chooseGroomFrame(tube.positions);
    EXPECT_TRUE(isPowerOfTwo(f.scale)) << factor;
    EXPECT_TRUE(f.origin.isZero(0)) << factor;  // the centre is as near the origin, in sizes, as the tube's
    std::vector<Vec3> moved = tube.positions;
    moveIntoFrame(f, moved);
    Vec3 lo = moved[0], hi = moved[0];
    for (const Vec3& x : moved) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    EXPECT_GE((hi - lo).maxCoeff(), 1) << factor;
    EXPECT_LT((hi - lo).maxCoeff(), 2) << factor;
  }
}

TEST(GroomFrame, CoordinatesNearTheLargestDoubleDoNotOverflow) {
  const double big = 1.5e308;
  std::vector<Vec3> p = {Vec3(-big, -big, 0), Vec3(big, big, 1)};
  const GroomFrame f = chooseGroomFrame(p);
  ASSERT_TRUE(std::isfinite(f.scale));
  EXPECT_TRUE(isPowerOfTwo(f.scale));
  moveIntoFrame(f, p);
  for (const Vec3& x : p) EXPECT_TRUE(x.allFinite());
  EXPECT_EQ(p[1].x(), -p[0].x());
}

// The repro cases of the hardening issue: a tube 1e6 and 1e9 from the origin grooms as the same tube at the origin
// does, moved. Before the frame, float32 rounded every point at 1e9 to one value (and by ~5 root widths at 1e6).
TEST(GroomFrame, AFarTubeGroomsAsTheSameTubeNearTheOrigin) {
  const PolyMesh near = tubegen::makeTube(bentTube());
  const Groom reference = groom(near);
  ASSERT_TRUE(reference.frame.identity());
  ASSERT_GT(reference.strands, 0u);
  const double size = spread(reference.buffers.positions);
  for (double distance : {1e6, 1e9, 1e12}) {
    const Vec3 offset(distance, -0.5 * distance, 0.25 * distance);
    const Groom far = groom(transformed(near, 1, offset));
    ASSERT_EQ(far.strands, reference.strands) << distance;
    EXPECT_EQ(far.frame.scale, 1);
    EXPECT_LT((far.frame.origin - offset).norm(), 4) << distance;  // the bbox centre, near the offset
    // world = origin + frame: the same hair as the near tube's, moved by the offset. The input itself was rounded
    // at the offset's magnitude (ulp(1e12) ≈ 1.2e-4): allow that, no more.
    const double inputUlp = std::ldexp(1.0, std::ilogb(distance) - 52);
    const double tolerance = 1e-5 * size + 4 * inputUlp;
    EXPECT_LT(largestDifference(reference.buffers.positions, far.buffers.positions, offset - far.frame.origin, 1),
              tolerance)
        << distance;
    // Widths follow t, which is by arc length: equal up to the rounding of the moved points.
    ASSERT_EQ(far.buffers.width.size(), reference.buffers.width.size());
    for (size_t i = 0; i < far.buffers.width.size(); ++i)
      ASSERT_NEAR(far.buffers.width[i], reference.buffers.width[i], 1e-4 * reference.buffers.width[i]) << distance;
    EXPECT_GT(spread(far.buffers.positions), 0.99 * size) << distance;  // not collapsed
  }
}

// ×2^±664 is exact in binary: the tube is the same tube, and so is its hair, in a frame of size 1 to 2.
TEST(GroomFrame, AnExtremelyLargeOrSmallTubeGroomsAsItsOrdinaryCopy) {
  const PolyMesh tube = tubegen::makeTube(bentTube());
  const Groom reference = groom(tube);
  const double size = spread(reference.buffers.positions);
  for (int exponent : {664, -664, 1000, -1000}) {
    const double factor = std::ldexp(1.0, exponent);
    const Groom scaled = groom(transformed(tube, factor, Vec3::Zero()));
    ASSERT_EQ(scaled.strands, reference.strands) << exponent;
    EXPECT_TRUE(isPowerOfTwo(scaled.frame.scale));
    const double toFrame = factor / scaled.frame.scale;  // the reference tube's size in the scaled frame
    EXPECT_LT(largestDifference(reference.buffers.positions, scaled.buffers.positions, Vec3::Zero(), toFrame),
              1e-5 * size)
        << exponent;
    for (float w : scaled.buffers.width) ASSERT_TRUE(std::isfinite(w) && w >= 0) << exponent;
  }
}
