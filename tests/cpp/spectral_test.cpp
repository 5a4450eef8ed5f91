// Tests of the eigen solve and the harmonic field (docs/method.md §3) against analytic answers.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <cmath>
#include <vector>

#include "hairtubes/laplacian.h"
#include "hairtubes/spectral.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd x = a.array() - a.mean(), y = b.array() - b.mean();
  return x.dot(y) / (x.norm() * y.norm());
}

// Vertices with |z − z0| below tol (a ring of a generated cylinder).
std::vector<uint32_t> ringAt(const PolyMesh& m, double z0, double tol = 1e-9) {
  std::vector<uint32_t> r;
  for (size_t v = 0; v < m.vertexCount(); ++v)
    if (std::abs(m.positions[v].z() - z0) < tol) r.push_back(uint32_t(v));
  return r;
}

void expectMOrthonormal(const Eigenpairs& e, const Operators& ops, double tol) {
  const Eigen::MatrixXd G = e.vectors.transpose() * ops.mass.asDiagonal() * e.vectors;
  EXPECT_LT((G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff(), tol);
}

}  // namespace

TEST(SmallestEigenpairs, OpenCylinderApproachesAnalyticSpectrum) {
  // r = 1, ℓ = 4: axial (kπ/4)² = 0.617, 2.467; circumferential 1 (a pair); mixed 1 + 0.617 (a pair).
  const double l = 4;
  const PolyMesh m = tubegen::makeCylinder(1.0, l, 48, 48);
  const Operators ops = buildOperators(m, 1.5);
  const auto r = smallestEigenpairs(ops, 7);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_FALSE(r.value.dense);
  const Eigen::VectorXd& mu = r.value.values;
  const double a1 = std::pow(M_PI / l, 2), a2 = std::pow(2 * M_PI / l, 2);
  const double expected[7] = {0, a1, 1, 1, 1 + a1, 1 + a1, a2};
  EXPECT_NEAR(mu[0], 0, 1e-9);
  for (int k = 1; k < 7; ++k) EXPECT_NEAR(mu[k] / expected[k], 1.0, 0.02) << "k " << k;
  for (int k = 1; k < 7; ++k) EXPECT_LE(mu[k - 1], mu[k]);  // ascending
  expectMOrthonormal(r.value, ops, 1e-8);
  // Residuals of the generalized problem.
  for (int k = 0; k < 7; ++k) {
    const Eigen::VectorXd x = r.value.vectors.col(k);
    const Eigen::VectorXd res = ops.L * x - mu[k] * ops.mass.cwiseProduct(x);
    EXPECT_LT(res.norm(), 1e-6 * (1 + mu[k])) << "k " << k;
  }
}

TEST(SmallestEigenpairs, SpectraAgreesWithDenseOn200Vertices) {
  // ℓ = 16 keeps the 5 lowest modes axial and simple (4π/16 < 1/r), so eigenvectors are unique up to sign.
  const PolyMesh m = tubegen::makeCylinder(1.0, 16.0, 8, 24);
  ASSERT_EQ(m.vertexCount(), 200u);
  const Operators ops = buildOperators(m, 1.5);
  const auto sparse = smallestEigenpairs(ops, 5, 40);
  const auto dense = smallestEigenpairs(ops, 5, 1000);
  ASSERT_TRUE(sparse.ok()) << sparse.status.message;
  ASSERT_TRUE(dense.ok()) << dense.status.message;
  EXPECT_FALSE(sparse.value.dense);
  EXPECT_TRUE(dense.value.dense);
  EXPECT_GT(sparse.value.iterations, 0);
  EXPECT_EQ(dense.value.iterations, 0);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(sparse.value.values[k], dense.value.values[k], 1e-8) << "k " << k;
    const Eigen::VectorXd a = sparse.value.vectors.col(k), b = dense.value.vectors.col(k);
    // Canonical sign: equal, not merely equal up to sign.
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6) << "k " << k;
  }
  expectMOrthonormal(dense.value, ops, 1e-10);
}

TEST(SmallestEigenpairs, CanonicalSignRule) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 6.0, 10, 30);
  const auto r = smallestEigenpairs(buildOperators(m), 5);
  ASSERT_TRUE(r.ok());
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd x = r.value.vectors.col(k);
    const double half = 0.5 * x.cwiseAbs().maxCoeff();
    Eigen::Index first = 0;
    while (std::abs(x[first]) <= half) ++first;
    EXPECT_GT(x[first], 0) << "k " << k;
  }
}

TEST(SmallestEigenpairs, FiedlerVectorOfLongCylinderIsCosineAlongAxis) {
  const double l = 10;
  const PolyMesh m = tubegen::makeCylinder(1.0, l, 16, 60);
  const auto r = smallestEigenpairs(buildOperators(m), 5);
  ASSERT_TRUE(r.ok()) << r.status.message;
  const Eigen::VectorXd x1 = r.value.vectors.col(1);
  Eigen::VectorXd c(x1.size());
  for (Eigen::Index v = 0; v < x1.size(); ++v) c[v] = std::cos(M_PI * m.positions[size_t(v)].z() / l);
  EXPECT_GT(std::abs(correlation(x1, c)), 0.999);
  // Monotone in z: ring means strictly ordered.
  std::vector<double> ringMean;
  for (int k = 0; k <= 60; ++k) {
    const auto ring = ringAt(m, l * k / 60.0, 1e-6);
    ASSERT_EQ(ring.size(), 16u);
    double s = 0;
    for (uint32_t v : ring) s += x1[v];
    ringMean.push_back(s / 16);
  }
  const double sgn = ringMean.back() > ringMean.front() ? 1 : -1;
  for (size_t k = 1; k < ringMean.size(); ++k) EXPECT_GT(sgn * (ringMean[k] - ringMean[k - 1]), 0) << k;
}

TEST(SmallestEigenpairs, NegativeShiftWorksWhereSigmaZeroIsSingular) {
  // The pitfall docs/method.md §3 names: L·1 = 0, so factorizing L − 0·M hits a zero pivot (D has an entry at
  // rounding level), and shift-invert with σ = 0 multiplies by garbage. Our σ < 0 makes L − σM definite.
  const PolyMesh m = tubegen::makeCylinder(0.4, 3.0, 12, 20);
  const Operators ops = buildOperators(m);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(ops.L);
  const Eigen::VectorXd d = ldlt.vectorD();
  EXPECT_LT(d.cwiseAbs().minCoeff(), 1e-10 * d.cwiseAbs().maxCoeff());

  const auto r = smallestEigenpairs(ops, 5);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_NEAR(r.value.values[0], 0, 1e-10);
  // The constant mode, M-normalized: 1/√area.
  const Eigen::VectorXd x0 = r.value.vectors.col(0);
  const double c = 1 / std::sqrt(ops.mass.sum());
  EXPECT_LT((x0.array() - c).abs().maxCoeff(), 1e-7);
  EXPECT_GT(r.value.values[1], 1e-3);
}

TEST(SmallestEigenpairs, OneZeroPerComponentOnTheSparsePath) {
  const PolyMesh m = tubegen::merge({tubegen::makeCylinder(0.5, 3.0, 12, 20), tubegen::makeCylinder(0.3, 2.0, 10, 15)});
  const auto r = smallestEigenpairs(buildOperators(m), 5);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_FALSE(r.value.dense);
  EXPECT_NEAR(r.value.values[0], 0, 1e-9);
  EXPECT_NEAR(r.value.values[1], 0, 1e-9);
  EXPECT_GT(r.value.values[2], 1e-2);
}

TEST(SmallestEigenpairs, DeterministicBitwise) {
  tubegen::TubeSpec s;
  s.around = 12;
  s.along = 40;
  s.bend = 1.0;
  s.tipRadius = 0.1;
  const Operators ops = buildOperators(tubegen::makeTube(s));
  const auto a = smallestEigenpairs(ops, 5), b = smallestEigenpairs(ops, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value.iterations, b.value.iterations);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(a.value.values[k], b.value.values[k]);
  EXPECT_TRUE((a.value.vectors.array() == b.value.vectors.array()).all());
}

TEST(SmallestEigenpairs, TinyComponentTakesTheDensePath) {
  // Unit square, λ = 1.5, M = ¼I: L_f = ½K + λqqᵀ has eigenvalues 0, 1, 1, 4λ, so μ = 0, 4, 4, 16λ.
  const PolyMesh quad = tubegen::makeGrid(1, 1);
  const Operators ops = buildOperators(quad, 1.5);
  const auto r = smallestEigenpairs(ops, 5);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.dense);
  ASSERT_EQ(r.value.values.size(), 4);  // only #V pairs exist
  const double expected[4] = {0, 4, 4, 24};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.value.values[k], expected[k], 1e-12);
  expectMOrthonormal(r.value, ops, 1e-12);
  const auto three = smallestEigenpairs(ops, 3);
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three.value.vectors.cols(), 3);
}

TEST(SmallestEigenpairs, RejectsBadArguments) {
  const Operators ops = buildOperators(tubegen::makeGrid(2, 2));
  EXPECT_EQ(smallestEigenpairs(ops, 0).status.code, StatusCode::InvalidArgument);
  EXPECT_EQ(smallestEigenpairs(Operators{}, 5).status.code, StatusCode::InvalidArgument);
  Operators bad = ops;
  bad.mass[0] = 0;
  EXPECT_EQ(smallestEigenpairs(bad, 3).status.code, StatusCode::InvalidArgument);
}

TEST(HarmonicField, LinearAlongCylinderAndExactOnLoops) {
  const double l = 3;
  const PolyMesh m = tubegen::makeCylinder(0.5, l, 16, 30);
  const Operators ops = buildOperators(m);
  const auto zero = ringAt(m, 0), one = ringAt(m, l);
  ASSERT_EQ(zero.size(), 16u);
  ASSERT_EQ(one.size(), 16u);
  const auto r = harmonicField(ops, zero, one);
  ASSERT_TRUE(r.ok()) << r.status.message;
  double err = 0;
  for (size_t v = 0; v < m.vertexCount(); ++v) err = std::max(err, std::abs(r.value[v] - m.positions[v].z() / l));
  EXPECT_LT(err, 1e-3);
  for (uint32_t v : zero) EXPECT_EQ(r.value[v], 0.0);
  for (uint32_t v : one) EXPECT_EQ(r.value[v], 1.0);
  EXPECT_GE(r.value.minCoeff(), 0.0);
  EXPECT_LE(r.value.maxCoeff(), 1.0);
}

TEST(HarmonicField, BentTaperedTubeIsMonotoneAlongRings) {
  tubegen::TubeSpec s;
  s.around = 12;
  s.along = 30;
  s.bend = 1.5;
  s.tipRadius = 0.1;
  const PolyMesh m = tubegen::makeTube(s);
  const Operators ops = buildOperators(m);
  std::vector<uint32_t> first, last;  // ring-major vertex order of makeTube
  for (int i = 0; i < 12; ++i) {
    first.push_back(uint32_t(i));
    last.push_back(uint32_t(29 * 12 + i));
  }
  const auto r = harmonicField(ops, first, last);
  ASSERT_TRUE(r.ok()) << r.status.message;
  for (int k = 1; k < 30; ++k) EXPECT_GT(r.value[k * 12], r.value[(k - 1) * 12]) << k;
}

TEST(HarmonicField, ReportsBadLoops) {
  const PolyMesh m = tubegen::makeCylinder(0.5, 2.0, 8, 6);
  const Operators ops = buildOperators(m);
  const auto zero = ringAt(m, 0), one = ringAt(m, 2.0);
  EXPECT_EQ(harmonicField(ops, {}, one).status.code, StatusCode::InvalidArgument);
  EXPECT_EQ(harmonicField(ops, zero, {}).status.code, StatusCode::InvalidArgument);
  std::vector<uint32_t> overlap = one;
  overlap.push_back(zero[0]);
  const auto o = harmonicField(ops, zero, overlap);
  EXPECT_EQ(o.status.code, StatusCode::InvalidArgument);
  EXPECT_NE(o.status.message.find("overlap"), std::string::npos);
  EXPECT_EQ(harmonicField(ops, zero, {9999}).status.code, StatusCode::InvalidArgument);

  // A second piece touching neither loop makes the reduced system singular: SolverFailed, not NaN.
  const PolyMesh two = tubegen::merge({m, tubegen::makeGrid(2, 2)});
  const auto s = harmonicField(buildOperators(two), zero, one);
  EXPECT_EQ(s.status.code, StatusCode::SolverFailed);
}
