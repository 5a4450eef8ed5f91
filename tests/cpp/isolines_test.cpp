// Level sets on polygon meshes (docs/method.md §4): known lengths on cylinders of every face kind, level sets through
// vertices, open arcs, saddles, and exact surface-point round trips.
#include <gtest/gtest.h>

#include <cmath>

#include "hairtubes/isolines.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd coordinate(const PolyMesh& m, int axis, double scale = 1) {
  Eigen::VectorXd f(m.vertexCount());
  for (size_t v = 0; v < m.vertexCount(); ++v) f[v] = m.positions[v][axis] * scale;
  return f;
}

// Perimeter of the regular `around`-gon inscribed in a circle of radius r.
double polygonPerimeter(int around, double r) { return 2 * around * r * std::sin(kPi / around); }

// Least-squares barycentrics of p in fan triangle (face, corner) and the reconstruction error.
SurfacePoint locate(const PolyMesh& m, SurfacePoint t, const Vec3& p, double* err) {
  const uint32_t* v = m.face(t.face);
  const size_t n = m.faceSize(t.face);
  const Vec3 c = faceCenter(m, t.face);
  const Vec3 e1 = m.positions[v[t.corner]] - c, e2 = m.positions[v[(t.corner + 1) % n]] - c, d = p - c;
  Eigen::Matrix2d g;
  g << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
  const Eigen::Vector2d b = g.ldlt().solve(Eigen::Vector2d(e1.dot(d), e2.dot(d)));
  t.b1 = b[0];
  t.b2 = b[1];
  *err = (surfacePosition(m, t) - p).norm();
  return t;
}

// Every point is reproduced by its SurfacePoint, and every segment i → i+1 lies in where[i]'s triangle.
void expectSurfaceConsistent(const PolyMesh& m, const Isoline& iso) {
  const size_t k = iso.points.size();
  ASSERT_EQ(iso.where.size(), k);
  for (size_t i = 0; i < k; ++i) {
    EXPECT_LT((surfacePosition(m, iso.where[i]) - iso.points[i]).norm(), 1e-12);
    const SurfacePoint& w = iso.where[i];
    EXPECT_GE(w.b1, -1e-12);
    EXPECT_GE(w.b2, -1e-12);
    EXPECT_LE(w.b1 + w.b2, 1 + 1e-12);
    if (i + 1 == k && !iso.closed) break;
    double err;
    const SurfacePoint q = locate(m, w, iso.points[(i + 1) % k], &err);
    EXPECT_LT(err, 1e-10);
    EXPECT_GE(q.b1, -1e-9);
    EXPECT_GE(q.b2, -1e-9);
    EXPECT_LE(q.b1 + q.b2, 1 + 1e-9);
  }
}

tubegen::TubeSpec cylinderSpec(tubegen::Faces faces) {
  tubegen::TubeSpec s;
  s.around = 24;
  s.along = 11;
  s.length = 2.0;
  s.radius = 0.3;
  s.faces = faces;
  return s;
}

}  // namespace

TEST(Isolines, CylinderLoopHasPolygonPerimeterOnEveryFaceKind) {
  for (tubegen::Faces faces : {tubegen::Faces::Quads, tubegen::Faces::Triangles, tubegen::Faces::Mixed,
                               tubegen::Faces::NGons}) {
    const PolyMesh m = tubegen::makeTube(cylinderSpec(faces));
    const Eigen::VectorXd z = coordinate(m, 2);
    for (double iso : {0.73, 1.0 + 1e-9, 1.37}) {
      const std::vector<Isoline> lines = traceIsolines(m, z, iso);
      ASSERT_EQ(lines.size(), 1u) << int(faces);
      const Isoline& l = lines[0];
      EXPECT_TRUE(l.closed);
      EXPECT_EQ(l.value, iso);
      // The fan makes z linear on every triangle, so the level set is the planar section: the 24-gon on
      // planar faces; a brick hexagon spans two quads (non-planar), its centre dips inside, the loop is shorter.
      if (faces == tubegen::Faces::NGons) {
        EXPECT_LT(l.length(), polygonPerimeter(24, 0.3));
        EXPECT_GT(l.length(), 0.99 * polygonPerimeter(24, 0.3));
      } else {
        EXPECT_NEAR(l.length(), polygonPerimeter(24, 0.3), 1e-12) << int(faces);
      }
      for (const Vec3& p : l.points) EXPECT_NEAR(p.z(), iso, 1e-12);
      expectSurfaceConsistent(m, l);
    }
  }
}

TEST(Isolines, LevelThroughVerticesIsOneLoopWithoutRepeats) {
  for (tubegen::Faces faces : {tubegen::Faces::Quads, tubegen::Faces::Triangles, tubegen::Faces::NGons}) {
    const PolyMesh m = tubegen::makeTube(cylinderSpec(faces));
    const Eigen::VectorXd z = coordinate(m, 2);
    const double iso = m.positions[3 * 24].z();  // exactly the height of ring 3
    const std::vector<Isoline> lines = traceIsolines(m, z, iso);
    ASSERT_EQ(lines.size(), 1u);
    const Isoline& l = lines[0];
    EXPECT_TRUE(l.closed);
    ASSERT_EQ(l.points.size(), 24u) << "the ring's vertices, each once";
    for (size_t i = 0; i < l.points.size(); ++i)
      EXPECT_GT((l.points[i] - l.points[(i + 1) % l.points.size()]).norm(), 1e-3);
    EXPECT_NEAR(l.length(), polygonPerimeter(24, 0.3), 1e-12);
    expectSurfaceConsistent(m, l);
  }
}

TEST(Isolines, LevelAtAnOpenEndTouchesTheBoundary) {
  // A value ≥ iso counts as above: at iso = 0 every vertex is above (nothing), at iso = top only the top
  // ring is above and the faces below it give the boundary ring itself, closed.
  const PolyMesh m = tubegen::makeTube(cylinderSpec(tubegen::Faces::Quads));
  const Eigen::VectorXd z = coordinate(m, 2);
  EXPECT_TRUE(traceIsolines(m, z, 0.0).empty());
  EXPECT_TRUE(traceIsolines(m, z, -1.0).empty());
  EXPECT_TRUE(traceIsolines(m, z, 2.5).empty());
  const std::vector<Isoline> top = traceIsolines(m, z, 2.0);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_TRUE(top[0].closed);
  EXPECT_NEAR(top[0].length(), polygonPerimeter(24, 0.3), 1e-12);
}

TEST(Isolines, OpenArcsOnGridsAndCards) {
  for (bool tri : {false, true}) {
    const PolyMesh g = tubegen::makeGrid(6, 4, 1.0, tri);
    const Eigen::VectorXd x = coordinate(g, 0);
    for (double iso : {2.5, 2.0, 0.25}) {
      const std::vector<Isoline> lines = traceIsolines(g, x, iso);
      ASSERT_EQ(lines.size(), 1u);
      const Isoline& l = lines[0];
      EXPECT_FALSE(l.closed);
      EXPECT_NEAR(l.length(), 4.0, 1e-12);
      const double y0 = l.points.front().y(), y1 = l.points.back().y();
      EXPECT_NEAR(std::min(y0, y1), 0.0, 1e-12);
      EXPECT_NEAR(std::max(y0, y1), 4.0, 1e-12);
      for (const Vec3& p : l.points) EXPECT_NEAR(p.x(), iso, 1e-12);
      expectSurfaceConsistent(g, l);
    }
  }
  const PolyMesh card = tubegen::makeCard(0.5, 3.0, 6, 30, 0.8);
  const Eigen::VectorXd u = coordinate(card, 0);  // across the card: one arc along its length
  const std::vector<Isoline> lines = traceIsolines(card, u, 0.01);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_FALSE(lines[0].closed);
  expectSurfaceConsistent(card, lines[0]);
}

TEST(Isolines, SaddleHexagonGivesThreeArcs) {
  // One hexagon with alternating values: the centre (average ½) is above 0.4, each low corner is cut off.
  PolyMesh m;
  for (int i = 0; i < 6; ++i) m.positions.emplace_back(std::cos(kPi * i / 3), std::sin(kPi * i / 3), 0);
  m.addFace({0, 1, 2, 3, 4, 5});
  Eigen::VectorXd f(6);
  f << 1, 0, 1, 0, 1, 0;
  const std::vector<Isoline> lines = traceIsolines(m, f, 0.4);
  ASSERT_EQ(lines.size(), 3u);
  for (const Isoline& l : lines) {
    EXPECT_FALSE(l.closed);
    EXPECT_EQ(l.points.size(), 3u);  // edge, spoke, edge
    expectSurfaceConsistent(m, l);
  }
  // Deterministic order: by their first (face, corner) triangle.
  EXPECT_LT(lines[0].where[0].corner, lines[1].where[0].corner);
  EXPECT_LT(lines[1].where[0].corner, lines[2].where[0].corner);
}

TEST(Isolines, SeveralComponentsInFaceOrder) {
  const PolyMesh a = tubegen::makeCylinder(0.3, 2.0, 16, 8);
  tubegen::TubeSpec s = cylinderSpec(tubegen::Faces::Triangles);
  s.origin = Vec3(2, 0, 0);
  s.radius = 0.5;
  const PolyMesh m = tubegen::merge({a, tubegen::makeTube(s)});
  const std::vector<Isoline> lines = traceIsolines(m, coordinate(m, 2), 0.9);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].length(), polygonPerimeter(16, 0.3), 1e-12);
  EXPECT_NEAR(lines[1].length(), polygonPerimeter(24, 0.5), 1e-12);
  EXPECT_LT(lines[0].where[0].face, lines[1].where[0].face);
}

TEST(Isolines, RoundTripOnABentTaperedTwistedTube) {
  tubegen::TubeSpec s;
  s.bend = 1.5;
  s.tipRadius = 0.1;
  s.twist = 1.0;
  s.flatten = 0.6;
  s.faces = tubegen::Faces::Mixed;
  const PolyMesh m = tubegen::makeTube(s);
  Eigen::VectorXd f(m.vertexCount());
  for (size_t v = 0; v < m.vertexCount(); ++v) f[v] = m.positions[v].z() + 0.05 * std::sin(7 * m.positions[v].x());
  for (double iso : {0.3, 1.1, 2.0}) {
    const std::vector<Isoline> lines = traceIsolines(m, f, iso);
    ASSERT_FALSE(lines.empty());
    for (const Isoline& l : lines) {
      expectSurfaceConsistent(m, l);
      for (size_t i = 0; i < l.points.size(); ++i) {
        // The field interpolated with the corner weights is the isovalue (linear on each fan triangle).
        const std::vector<double> w = cornerWeights(m, l.where[i]);
        const uint32_t* fv = m.face(l.where[i].face);
        double val = 0;
        for (size_t c = 0; c < w.size(); ++c) val += w[c] * f[fv[c]];
        EXPECT_NEAR(val, iso, 1e-12);
      }
    }
  }
}

TEST(Isolines, CornerWeightsSumToOneAndReproduceThePosition) {
  const PolyMesh m = tubegen::makeTube(cylinderSpec(tubegen::Faces::NGons));
  for (uint32_t f : {0u, 7u, 31u}) {
    const size_t n = m.faceSize(f);
    SurfacePoint p{f, uint32_t(n - 1), 0.3, 0.45};
    const std::vector<double> w = cornerWeights(m, p);
    ASSERT_EQ(w.size(), n);
    double sum = 0;
    Vec3 x = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      sum += w[i];
      x += w[i] * m.positions[m.face(f)[i]];
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
    EXPECT_LT((x - surfacePosition(m, p)).norm(), 1e-15);
  }
}

TEST(Isolines, WrongSizedFieldGivesNothing) {
  const PolyMesh m = tubegen::makeCylinder(0.3, 2.0, 8, 4);
  EXPECT_TRUE(traceIsolines(m, Eigen::VectorXd::Zero(3), 0.5).empty());
}

TEST(Isolines, FaceRangesOverloadGivesTheSameCurves) {
  tubegen::TubeSpec s;
  s.bend = 1.0;
  s.faces = tubegen::Faces::Mixed;
  const PolyMesh m = tubegen::makeTube(s);
  const Eigen::VectorXd z = coordinate(m, 2);
  const FaceRanges r = faceRanges(m, z);
  ASSERT_EQ(r.min.size(), m.faceCount());
  for (double iso : {0.1, 0.77, 1.5}) {
    const std::vector<Isoline> a = traceIsolines(m, z, iso), b = traceIsolines(m, z, iso, r);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].points.size(), b[i].points.size());
      for (size_t j = 0; j < a[i].points.size(); ++j) EXPECT_EQ(a[i].points[j], b[i].points[j]);
    }
  }
}
