// The fast level-set tracer (bucket index of the face ranges, storage reused between calls) against the
// straightforward one (isolines_reference.h): the same curves, bit for bit, on random fields over tubes of every
// face kind, forks, cards, ring tubes, a branching and a non-manifold mesh, at random values and at values equal
// to vertex values (ties decide above/below) and near bucket edges.
#include <gtest/gtest.h>

#include <cstring>

#include "hairtubes/isolines.h"
#include "hairtubes/rng.h"
#include "isolines_reference.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Bit-identical curves: count, order, closedness, every point and surface point.
void expectSameCurves(const std::vector<Isoline>& want, const std::vector<Isoline>& got, const std::string& what) {
  ASSERT_EQ(want.size(), got.size()) << what;
  for (size_t i = 0; i < want.size(); ++i) {
    const Isoline &a = want[i], &b = got[i];
    ASSERT_TRUE(sameBits(a.value, b.value)) << what;
    ASSERT_EQ(a.closed, b.closed) << what << " curve " << i;
    ASSERT_EQ(a.points.size(), b.points.size()) << what << " curve " << i;
    ASSERT_EQ(b.where.size(), b.points.size()) << what << " curve " << i;
    for (size_t j = 0; j < a.points.size(); ++j) {
      for (int k = 0; k < 3; ++k) ASSERT_TRUE(sameBits(a.points[j][k], b.points[j][k])) << what << " curve " << i << " point " << j;
      ASSERT_EQ(a.where[j].face, b.where[j].face) << what << " curve " << i << " point " << j;
      ASSERT_EQ(a.where[j].corner, b.where[j].corner) << what << " curve " << i << " point " << j;
      ASSERT_TRUE(sameBits(a.where[j].b1, b.where[j].b1) && sameBits(a.where[j].b2, b.where[j].b2)) << what;
    }
  }
}

struct NamedMesh {
  std::string name;
  PolyMesh mesh;
};

std::vector<NamedMesh> meshes() {
  std::vector<NamedMesh> out;
  for (tubegen::Faces faces : {tubegen::Faces::Quads, tubegen::Faces::Triangles, tubegen::Faces::Mixed,
                               tubegen::Faces::NGons}) {
    tubegen::TubeSpec s;
    s.around = 12;
    s.along = 30;
    s.bend = 1.2;
    s.twist = 0.7;
    s.tipRadius = 0.1;
    s.faces = faces;
    s.tipCap = tubegen::Cap::Dome;
    out.push_back({"tube faces " + std::to_string(int(faces)), tubegen::makeTube(s)});
  }
  tubegen::TubeSpec ringlet;
  ringlet.ringletTurns = 3;
  ringlet.along = 60;
  ringlet.around = 10;
  ringlet.rootCap = tubegen::Cap::Fan;
  out.push_back({"ringlet", tubegen::makeTube(ringlet)});
  tubegen::SkinSpec fork = tubegen::skinFork(true);
  fork.cell *= 2;  // coarser: the test traces white noise, thousands of curves a value on the fine skin
  out.push_back({"fork", tubegen::makeSkinTree(fork)});
  out.push_back({"card", tubegen::makeCard(0.6, 3, 6, 30, 0.5)});
  tubegen::CardSpec jagged;
  jagged.jitter = 0.3;
  jagged.teeth = 4;
  jagged.toothDepth = 0.3;
  jagged.triangles = true;
  out.push_back({"jagged card", tubegen::makeShapedCard(jagged)});
  out.push_back({"fingered sheet", tubegen::makeShapedCard(tubegen::fingeredSheetSpec())});
  out.push_back({"torus", tubegen::makeTorus(1.5, 0.4, 12, 40)});
  out.push_back({"irregular ring tube", tubegen::makeRingTube(tubegen::irregularRingTubeSpec())});
  out.push_back({"branching", tubegen::makeBranching(12, 20)});
  out.push_back({"non-manifold", tubegen::makeNonManifold()});
  out.push_back({"hexagon", tubegen::makeNgon(6)});
  return out;
}

// Field kinds: smooth along a direction with noise, white noise, a few levels only (many ties), and smooth with
// one far outlier (a face spanning almost the whole range, so the index must use fewer buckets).
Eigen::VectorXd randomField(const PolyMesh& m, int kind, Rng& rng) {
  Eigen::VectorXd f(Eigen::Index(m.vertexCount()));
  const Vec3 dir = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    const double along = m.positions[v].dot(dir);
    switch (kind) {
      case 0: f[Eigen::Index(v)] = along + 0.05 * rng.uniform(-1, 1); break;
      case 1: f[Eigen::Index(v)] = rng.uniform(-2, 3); break;
      case 2: f[Eigen::Index(v)] = 0.25 * double(int(rng.uniform(0, 5))); break;
      default: f[Eigen::Index(v)] = along; break;
    }
  }
  if (kind == 3 && f.size() > 0) f[Eigen::Index(rng.next() % uint64_t(f.size()))] = 1e6;
  return f;
}

// Values to trace: random over the range and a little beyond, vertex values (ties), and values at bucket edges.
std::vector<double> traceValues(const Eigen::VectorXd& f, const FaceRanges& r, Rng& rng) {
  std::vector<double> values;
  const double lo = f.minCoeff(), hi = std::min(f.maxCoeff(), 10.0);
  for (int i = 0; i < 12; ++i) values.push_back(rng.uniform(lo - 0.1, hi + 0.1));
  for (int i = 0; i < 8; ++i) values.push_back(f[Eigen::Index(rng.next() % uint64_t(f.size()))]);
  values.push_back(lo);
  values.push_back(f.maxCoeff());
  const size_t K = r.bucketStart.empty() ? 0 : r.bucketStart.size() - 1;
  for (size_t k = 1; k < K; k += std::max<size_t>(1, K / 6)) {
    const double edge = r.bucketLo + double(k) / r.bucketScale;
    values.push_back(edge);
    values.push_back(std::nextafter(edge, -1e300));
  }
  return values;
}

}  // namespace

TEST(IsolinesIndex, BucketsListTheirFacesInOrderAndCoverEveryFaceRange) {
  tubegen::TubeSpec s;
  s.faces = tubegen::Faces::Mixed;
  const PolyMesh m = tubegen::makeTube(s);
  Eigen::VectorXd z(Eigen::Index(m.vertexCount()));
  for (size_t v = 0; v < m.vertexCount(); ++v) z[Eigen::Index(v)] = m.positions[v].z();
  FaceRanges r = faceRanges(m, z);
  indexFaceRanges(r);
  const size_t K = r.bucketStart.size() - 1;
  ASSERT_GT(K, 1u);
  EXPECT_LE(r.bucketFaces.size(), 8 * m.faceCount());
  std::vector<int> seen(m.faceCount(), 0);
  for (size_t k = 0; k < K; ++k)
    for (uint32_t i = r.bucketStart[k]; i < r.bucketStart[k + 1]; ++i) {
      if (i > r.bucketStart[k]) {
        EXPECT_LT(r.bucketFaces[i - 1], r.bucketFaces[i]);
      }
      ++seen[r.bucketFaces[i]];
    }
  for (int c : seen) EXPECT_GE(c, 1);
}

TEST(IsolinesIndex, DegenerateRangesIndexToOneBucketOrNone) {
  FaceRanges none;
  indexFaceRanges(none);
  EXPECT_TRUE(none.bucketStart.empty());
  const PolyMesh m = tubegen::makeCylinder(0.3, 2.0, 8, 4);
  FaceRanges flat = faceRanges(m, Eigen::VectorXd::Constant(Eigen::Index(m.vertexCount()), 0.5));
  indexFaceRanges(flat);
  ASSERT_EQ(flat.bucketStart.size(), 2u);  // zero span: one bucket holding every face
  EXPECT_EQ(flat.bucketFaces.size(), m.faceCount());
  EXPECT_TRUE(traceIsolines(m, Eigen::VectorXd::Constant(Eigen::Index(m.vertexCount()), 0.5), 0.5, flat).empty());
}

TEST(IsolinesIndex, IndexedTracesEqualTheReferenceBitForBit) {
  Rng rng(20261217);
  size_t traced = 0, curves = 0;
  for (const NamedMesh& nm : meshes()) {
    const PolyMesh& m = nm.mesh;
    ASSERT_GT(m.faceCount(), 0u) << nm.name;
    for (int kind = 0; kind < 4; ++kind)
      for (int rep = 0; rep < 2; ++rep) {
        const Eigen::VectorXd f = randomField(m, kind, rng);
        const FaceRanges plain = faceRanges(m, f);
        FaceRanges indexed = plain;
        indexFaceRanges(indexed);
        ASSERT_FALSE(indexed.bucketStart.empty()) << nm.name;
        for (double v : traceValues(f, indexed, rng)) {
          const std::string what = nm.name + " kind " + std::to_string(kind) + " value " + std::to_string(v);
          const std::vector<Isoline> want = isoref::traceIsolines(m, f, v);
          expectSameCurves(want, traceIsolines(m, f, v), what + " (no ranges)");
          expectSameCurves(want, traceIsolines(m, f, v, plain), what + " (ranges)");
          expectSameCurves(want, traceIsolines(m, f, v, indexed), what + " (indexed)");
          ++traced;
          curves += want.size();
        }
      }
  }
  EXPECT_GT(traced, 3000u);
  EXPECT_GT(curves, 3000u);  // the comparisons are not of empty results
}

TEST(IsolinesIndex, AHugeLevelSetAndTheTracesAfterItAreExact) {
  // White noise on a 300 × 300 grid: over 2^16 crossings at ½, so the tracer gives its storage back after it.
  const PolyMesh grid = tubegen::makeGrid(300, 300, 0.01);
  Rng rng(3);
  Eigen::VectorXd noise(Eigen::Index(grid.vertexCount()));
  for (Eigen::Index v = 0; v < noise.size(); ++v) noise[v] = rng.uniform();
  const std::vector<Isoline> huge = isoref::traceIsolines(grid, noise, 0.5);
  size_t points = 0;
  for (const Isoline& l : huge) points += l.points.size();
  EXPECT_GT(points, size_t(1) << 16);
  expectSameCurves(huge, traceIsolines(grid, noise, 0.5), "grid noise");
  tubegen::TubeSpec s;
  const PolyMesh tube = tubegen::makeTube(s);
  Eigen::VectorXd z(Eigen::Index(tube.vertexCount()));
  for (size_t v = 0; v < tube.vertexCount(); ++v) z[Eigen::Index(v)] = tube.positions[v].z();
  for (double v : {1.3, 2.0, 3.7}) expectSameCurves(isoref::traceIsolines(tube, z, v), traceIsolines(tube, z, v), "tube after");
}
