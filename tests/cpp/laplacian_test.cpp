// Tests of the polygon Laplacian (docs/method.md §2) against its known answers.
#include <gtest/gtest.h>

// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's tridiagonalization.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Eigenvalues>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "hairtubes/laplacian.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

Eigen::MatrixX3d square() {
  Eigen::MatrixX3d X(4, 3);
  X << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  return X;
}

double maxAbs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

Eigen::MatrixXd dense(const Operators& ops) { return Eigen::MatrixXd(ops.L); }

// A wavy, bent, tapered tube with the given face type (and a fixed non-planar wobble).
PolyMesh bentTube(tubegen::Faces faces, int around = 8, int along = 10) {
  tubegen::TubeSpec s;
  s.around = around;
  s.along = along;
  s.length = 2.0;
  s.radius = 0.4;
  s.tipRadius = 0.2;
  s.bend = 1.2;
  s.twist = 0.5;
  s.flatten = 0.7;
  s.faces = faces;
  return tubegen::makeTube(s);
}

// Independent cotan Laplacian of a triangle mesh: L_ij = −½ Σ cot(opposite angles), L_ii = −Σ_j L_ij.
Eigen::MatrixXd cotanLaplacian(const PolyMesh& m) {
  const int n = int(m.vertexCount());
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    for (int k = 0; k < 3; ++k) {
      const uint32_t o = v[k], i = v[(k + 1) % 3], j = v[(k + 2) % 3];
      const Vec3 a = m.positions[i] - m.positions[o], b = m.positions[j] - m.positions[o];
      const double cot = a.dot(b) / a.cross(b).norm();
      L(i, j) -= 0.5 * cot;
      L(j, i) -= 0.5 * cot;
      L(i, i) += 0.5 * cot;
      L(j, j) += 0.5 * cot;
    }
  }
  return L;
}

double totalArea(const PolyMesh& m) {
  double a = 0;
  for (size_t f = 0; f < m.faceCount(); ++f) a += faceVectorArea(m, f).norm();
  return a;
}

}  // namespace

TEST(LocalLaplacian, UnitSquareLambdaOneIsExact) {
  Eigen::Matrix4d expected;
  expected << 1.5, -1, .5, -1, -1, 1.5, -1, .5, .5, -1, 1.5, -1, -1, .5, -1, 1.5;
  const Eigen::MatrixXd L = localLaplacian(square(), 1.0);
  EXPECT_LT(maxAbs(L - expected), 1e-14);
}

TEST(LocalLaplacian, UnitSquareGeneralLambda) {
  Eigen::Matrix4d half;
  half << 1, 0, -1, 0, 0, 1, 0, -1, -1, 0, 1, 0, 0, -1, 0, 1;
  half *= 0.5;
  const Eigen::Vector4d q(1, -1, 1, -1);
  for (double lambda : {0.0, 0.25, 1.5, 7.0}) {
    const Eigen::MatrixXd L = localLaplacian(square(), lambda);
    EXPECT_LT(maxAbs(L - (half + lambda * q * q.transpose())), 1e-13) << "lambda " << lambda;
  }
}

TEST(LocalLaplacian, TrianglesAreCotanForEveryLambda) {
  Eigen::MatrixX3d X(3, 3);
  X << 0.1, -0.2, 0.3, 1.3, 0.1, -0.2, 0.4, 0.9, 0.5;
  PolyMesh m;
  for (int i = 0; i < 3; ++i) m.positions.push_back(X.row(i).transpose());
  m.addFace({0, 1, 2});
  const Eigen::MatrixXd ref = cotanLaplacian(m);
  for (double lambda : {0.0, 1.5, 7.0}) EXPECT_LT(maxAbs(localLaplacian(X, lambda) - ref), 1e-13);
}

TEST(LocalLaplacian, LinearFunctionsHaveExactDirichletEnergyOnPlanarNGons) {
  // On a planar polygon G recovers the gradient of a linear function exactly and D − EG annihilates it, so
  // uᵀ L_f u = A_f |∇u|² for every λ (de Goes et al. 2020, §3 consistency).
  for (int n : {3, 4, 5, 6, 9, 20}) {
    Eigen::MatrixX3d X(n, 3);
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * i / n;
      const double r = 1.0 + 0.2 * ((i * 7) % 3);  // irregular but star-shaped
      X.row(i) << r * std::cos(t), 0.7 * r * std::sin(t), 0;
    }
    PolyMesh m;
    std::vector<uint32_t> f;
    for (int i = 0; i < n; ++i) {
      m.positions.push_back(X.row(i).transpose());
      f.push_back(uint32_t(i));
    }
    m.addFace(f);
    const double area = faceVectorArea(m, 0).norm();
    const Vec3 grad(0.3, -1.1, 0);
    Eigen::VectorXd u(n);
    for (int i = 0; i < n; ++i) u[i] = grad.dot(X.row(i).transpose()) + 2.0;
    for (double lambda : {0.5, 1.5}) {
      const Eigen::MatrixXd L = localLaplacian(X, lambda);
      EXPECT_NEAR(u.dot(L * u), area * grad.squaredNorm(), 1e-12) << "n " << n;
      EXPECT_LT((L * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), 1e-13);
    }
  }
}

TEST(BuildOperators, InteriorRowOfUnitGrid) {
  const PolyMesh m = tubegen::makeGrid(4, 4);
  for (double lambda : {0.5, 1.5}) {
    const Eigen::MatrixXd L = dense(buildOperators(m, lambda));
    const int c = 2 * 5 + 2;  // vertex (2,2)
    for (int j = 0; j < 25; ++j) {
      const int dx = std::abs(j % 5 - 2), dy = std::abs(j / 5 - 2);
      double expect = 0;
      if (dx == 0 && dy == 0) expect = 2 + 4 * lambda;
      else if (dx + dy == 1) expect = -2 * lambda;
      else if (dx == 1 && dy == 1) expect = lambda - 0.5;
      EXPECT_NEAR(L(c, j), expect, 1e-13) << "column " << j;
    }
  }
}

TEST(BuildOperators, TriangleMeshIsCotan) {
  PolyMesh m = tubegen::makeGrid(5, 4, 1.0, true);
  for (size_t v = 0; v < m.vertexCount(); ++v) {  // deterministic jitter, in and out of plane
    m.positions[v] += Vec3(0.13 * std::sin(3.1 * v), 0.11 * std::cos(1.7 * v), 0.2 * std::sin(0.9 * v));
  }
  const Eigen::MatrixXd ref = cotanLaplacian(m);
  for (double lambda : {0.0, 1.5, 7.0}) EXPECT_LT(maxAbs(dense(buildOperators(m, lambda)) - ref), 1e-12);
  const PolyMesh cyl = tubegen::makeCylinder(0.5, 2.0, 10, 8, true);
  EXPECT_LT(maxAbs(dense(buildOperators(cyl, 1.5)) - cotanLaplacian(cyl)), 1e-12);
}

TEST(BuildOperators, SymmetricZeroRowSumsPsdAcrossFaceTypes) {
  using tubegen::Faces;
  for (Faces faces : {Faces::Quads, Faces::Triangles, Faces::Mixed, Faces::NGons}) {
    const PolyMesh m = bentTube(faces);
    const Operators ops = buildOperators(m, 1.5);
    const Eigen::MatrixXd L = dense(ops);
    EXPECT_EQ(maxAbs(L - L.transpose()), 0.0);  // exactly symmetric
    const double scale = L.diagonal().maxCoeff();
    EXPECT_LT((L * Eigen::VectorXd::Ones(L.rows())).cwiseAbs().maxCoeff(), 1e-12 * scale);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(L);
    EXPECT_GE(es.eigenvalues()[0], -1e-10 * scale);
    EXPECT_GT(es.eigenvalues()[1], 1e-6 * scale);  // connected: a single zero eigenvalue
    EXPECT_NEAR(ops.mass.sum(), totalArea(m), 1e-12 * totalArea(m));
    EXPECT_GT(ops.mass.minCoeff(), 0);
  }
}

TEST(BuildOperators, OneZeroEigenvaluePerComponent) {
  const PolyMesh m = tubegen::merge({tubegen::makeCylinder(0.3, 1.0, 6, 4), tubegen::makeGrid(3, 2),
                                     bentTube(tubegen::Faces::Mixed, 6, 5)});
  const Eigen::MatrixXd L = dense(buildOperators(m));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(L);
  const double scale = L.diagonal().maxCoeff();
  int zeros = 0;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) zeros += std::abs(es.eigenvalues()[i]) < 1e-9 * scale;
  EXPECT_EQ(zeros, 3);
}

TEST(BuildOperators, MassOfUnitGridSumsToArea) {
  const Operators ops = buildOperators(tubegen::makeGrid(3, 5, 0.5));
  EXPECT_NEAR(ops.mass.sum(), 3 * 5 * 0.25, 1e-14);
  EXPECT_NEAR(ops.mass[0], 0.25 / 4, 1e-15);          // corner: one quad
  EXPECT_NEAR(ops.mass[4 + 1], 4 * 0.25 / 4, 1e-15);  // interior: four quads
}

TEST(BuildOperators, InvariantUnderRigidMotion) {
  const PolyMesh m = bentTube(tubegen::Faces::Mixed);
  PolyMesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = R * p + Vec3(10.0, -3.0, 5.0);
  const Operators a = buildOperators(m), b = buildOperators(moved);
  EXPECT_LT(maxAbs(dense(a) - dense(b)), 1e-11);
  EXPECT_LT((a.mass - b.mass).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BuildOperators, InvariantUnderRelabellingAndOrientationFlip) {
  const PolyMesh m = bentTube(tubegen::Faces::NGons);
  const int n = int(m.vertexCount());
  std::vector<uint32_t> perm(static_cast<size_t>(n));  // old -> new, a fixed scramble
  for (int i = 0; i < n; ++i) perm[size_t(i)] = uint32_t((i * 37 + 11) % n);
  ASSERT_EQ(std::gcd(37, n), 1);
  PolyMesh p;
  p.positions.resize(size_t(n));
  for (int i = 0; i < n; ++i) p.positions[perm[size_t(i)]] = m.positions[size_t(i)];
  PolyMesh flipped;
  flipped.positions = m.positions;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    std::vector<uint32_t> face(m.face(f), m.face(f) + m.faceSize(f)), mapped;
    for (uint32_t v : face) mapped.push_back(perm[v]);
    p.addFace(mapped);
    std::reverse(face.begin(), face.end());
    flipped.addFace(face);
  }
  const Operators a = buildOperators(m), b = buildOperators(p), c = buildOperators(flipped);
  const Eigen::MatrixXd A = dense(a), B = dense(b);
  double err = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) err = std::max(err, std::abs(A(i, j) - B(perm[size_t(i)], perm[size_t(j)])));
  EXPECT_LT(err, 1e-12);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(a.mass[i], b.mass[perm[size_t(i)]], 1e-14);
  EXPECT_LT(maxAbs(A - dense(c)), 1e-12);
  EXPECT_LT((a.mass - c.mass).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(BuildOperators, LambdaIsRecorded) {
  EXPECT_EQ(buildOperators(tubegen::makeGrid(1, 1), 2.5).lambda, 2.5);
  const Operators empty = buildOperators(PolyMesh{});
  EXPECT_EQ(empty.L.rows(), 0);
}
