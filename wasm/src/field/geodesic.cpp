// Heat-method geodesic distance on the polygon operators (docs/method.md §12). See geodesic.h for the three steps.
//
// Both solves are SimplicialLDLT (AMD ordering, no SIMD: deterministic, so native and wasm agree bit for bit).
// L is singular (constants), so the Poisson step holds φ = 0 on every source and solves for the rest: L's rows
// and columns of the sources are replaced by the identity (the reduced system, without renumbering). That is
// the least-squares fit of ∇φ to X under the constraint φ_S = 0. The textbook "fix one value, then shift"
// (docs/method.md §12) is the same on a single source; on a source loop it leaves the loop's values ±0.01 apart on a bent 24×96 tube and is
// no more accurate elsewhere (measured on five bent tubes: errors against a reference within 0.001 of these).
#include "hairtubes/geodesic.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <string>

namespace hairtubes {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double, int>>;
using R = Result<Eigen::VectorXd>;

R fail(StatusCode code, const std::string& msg) { return R::failure(Status::error(code, "geodesic: " + msg)); }

// Mean length over face sides (an interior edge counts twice): the scale of the heat step's time.
double meanEdgeLength(const PolyMesh& mesh) {
  double sum = 0;
  size_t count = 0;
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    for (size_t i = 0; i < n; ++i) sum += (mesh.positions[v[(i + 1) % n]] - mesh.positions[v[i]]).norm();
    count += n;
  }
  return count ? sum / double(count) : 0.0;
}

// Connected components by shared vertices; label = the smallest vertex index of the component.
std::vector<uint32_t> componentLabels(const PolyMesh& mesh) {
  std::vector<uint32_t> parent(mesh.vertexCount());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* v = mesh.face(f);
    for (size_t i = 1; i < mesh.faceSize(f); ++i) {
      const uint32_t a = find(v[0]), b = find(v[i]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the smaller index stays the root
    }
  }
  for (uint32_t v = 0; v < parent.size(); ++v) parent[v] = find(v);
  return parent;
}

// A zero or negative pivot (relative to the largest) means a singular or indefinite system: report it instead of
// returning NaN later.
Status checkFactor(const Eigen::SimplicialLDLT<SpMat, Eigen::Lower>& ldlt, const char* what) {
  if (ldlt.info() != Eigen::Success)
    return Status::error(StatusCode::SolverFailed, std::string("geodesic: factorization of ") + what + " failed");
  const Eigen::VectorXd d = ldlt.vectorD();
  if (!d.allFinite() || !(d.minCoeff() > 1e-14 * d.cwiseAbs().maxCoeff()))
    return Status::error(StatusCode::SolverFailed, std::string("geodesic: ") + what + " is not positive definite");
  return Status::success();
}

// Step 1: one backward-Euler heat step from u₀ = 1 on the sources: (M + tL) u = M u₀.
// Right-hand side M·1_S, not the bare indicator: then a source vertex's heat scales with its area share, and a
// boundary source row (half the mass of an interior one) stays consistent, so the heat from a straight edge
// depends on the distance alone (the bare indicator bends it at the corners: 0.3 error on a 40-unit grid).
class HeatSolver {
 public:
  HeatSolver(const Operators& ops, const std::vector<uint8_t>& isSource) : ops_(ops) {
    const Eigen::Index n = ops.L.rows();
    heat0_.resize(n);
    for (Eigen::Index v = 0; v < n; ++v) heat0_[v] = isSource[v] ? ops.mass[v] : 0.0;
  }

  R solve(double t) {
    const SpMat A = heatMatrix(t);
    if (!analyzed_) {
      ldlt_.analyzePattern(A);  // the pattern does not depend on t: order once, refactor per retry
      analyzed_ = true;
    }
    ldlt_.factorize(A);
    const Status s = checkFactor(ldlt_, "M + tL");
    if (!s.ok()) return R::failure(s);
    return R::success(ldlt_.solve(heat0_));
  }

 private:
  // Lower triangle of M + tL.
  SpMat heatMatrix(double t) const {
    const Eigen::Index n = ops_.L.rows();
    Triplets trip;
    trip.reserve(size_t(ops_.L.nonZeros()) / 2 + size_t(n));
    for (Eigen::Index j = 0; j < n; ++j) {
      trip.emplace_back(int(j), int(j), ops_.mass[j]);
      for (SpMat::InnerIterator it(ops_.L, j); it; ++it)
        if (it.row() >= j) trip.emplace_back(int(it.row()), int(j), t * it.value());
    }
    SpMat A(n, n);
    A.setFromTriplets(trip.begin(), trip.end());
    return A;
  }

  const Operators& ops_;
  Eigen::VectorXd heat0_;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt_;
  bool analyzed_ = false;
};

bool allPositive(const Eigen::VectorXd& u) {
  for (Eigen::Index v = 0; v < u.size(); ++v)
    if (!(u[v] > 0)) return false;
  return true;
}

// The exact heat is positive on every vertex connected to a source, but the polygon L with λ > ½ is not an
// M-matrix and its heat kernel at t = h̄² can dip below zero far from the sources (measured: from ring 44 of a
// bent, tapered, twisted 24×96 tube with λ = 1.5, identical in long double, so not rounding); there X turns
// around and φ errs by 17–23 % of the length. Underflow far along a very long tube gives zeros. Either way,
// double t and retry: at 2h̄² that tube is positive everywhere and within 3 % of the reference.
constexpr int kMaxTimeDoublings = 8;

R positiveHeat(const Operators& ops, const std::vector<uint8_t>& isSource, double h) {
  HeatSolver heat(ops, isSource);
  double t = h * h;
  for (int attempt = 0; attempt <= kMaxTimeDoublings; ++attempt, t *= 2) {
    R u = heat.solve(t);
    if (!u.ok() || allPositive(u.value)) return u;
  }
  return fail(StatusCode::SolverFailed, "heat not positive everywhere even at t = " +
                                            std::to_string(1 << kMaxTimeDoublings) + " h^2");
}

// Steps 2 and the right-hand side of 3: b = Σ_f A_f G_fᵀ X_f with X_f = −G_f u / |G_f u|.
// Column i of G_f is n × d_i / (2A_f), d_i = x_{i−1} − x_{i+1} (docs/method.md §2), so A_f (G_fᵀ X)_i = ½ d_i · (X × n).
// The factor 1/(2A_f) cancels in X; dividing by the largest component first keeps |G_f u| from underflowing
// far from the sources, where u is exponentially small but its direction is still good.
Eigen::VectorXd divergenceOfUnitGradient(const PolyMesh& mesh, const Eigen::VectorXd& u) {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(Eigen::Index(mesh.vertexCount()));
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    auto x = [&](size_t i) -> const Vec3& { return mesh.positions[v[i % n]]; };
    // Vector area relative to the corner average, as laplacian.cpp does (accurate far from the origin).
    const Vec3 c = faceCenter(mesh, f);
    Vec3 a = Vec3::Zero(), s = Vec3::Zero();
    for (size_t i = 0; i < n; ++i) {
      a += (x(i) - c).cross(x(i + 1) - c);
      s += u[v[i]] * (x(i + n - 1) - x(i + 1));
    }
    const double area2 = a.norm();
    if (!(area2 > 0)) continue;  // cleanMesh drops degenerate faces; never divide by zero
    const Vec3 nrm = a / area2;
    Vec3 g = nrm.cross(s);  // ∝ G_f u
    const double scale = g.cwiseAbs().maxCoeff();
    if (!(scale > 0) || !std::isfinite(scale)) continue;  // flat u (no heat reached): no direction
    g /= scale;
    const Vec3 X = -g / g.norm();
    const Vec3 w = 0.5 * X.cross(nrm);
    for (size_t i = 0; i < n; ++i) b[v[i]] += (x(i + n - 1) - x(i + 1)).dot(w);
  }
  return b;
}

// Step 3: L φ = b with φ = 0 on the pinned vertices (the sources).
R solvePoisson(const Operators& ops, Eigen::VectorXd b, const std::vector<uint8_t>& pinned) {
  const Eigen::Index n = ops.L.rows();
  Triplets trip;
  trip.reserve(size_t(ops.L.nonZeros()) / 2 + size_t(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    if (pinned[j]) {
      trip.emplace_back(int(j), int(j), 1.0);
      b[j] = 0;
      continue;
    }
    for (SpMat::InnerIterator it(ops.L, j); it; ++it)
      if (it.row() >= j && !pinned[it.row()]) trip.emplace_back(int(it.row()), int(j), it.value());
  }
  SpMat A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt(A);
  const Status s = checkFactor(ldlt, "pinned L");
  if (!s.ok()) return R::failure(s);
  return R::success(ldlt.solve(b));
}

R heatGeodesicUnchecked(const PolyMesh& mesh, const Operators& ops, const std::vector<uint8_t>& isSource) {
  // A component without a source has no distance (and would make the Poisson system singular).
  const size_t n = mesh.vertexCount();
  const std::vector<uint32_t> component = componentLabels(mesh);
  std::vector<uint8_t> reached(n, 0);
  for (size_t v = 0; v < n; ++v)
    if (isSource[v]) reached[component[v]] = 1;
  for (size_t v = 0; v < n; ++v)
    if (!reached[component[v]])
      return fail(StatusCode::InvalidArgument, "vertex " + std::to_string(v) + " is not connected to any source");

  const double h = meanEdgeLength(mesh);
  if (!(h > 0) || !std::isfinite(h)) return fail(StatusCode::InvalidArgument, "mesh has no edge length");

  R u = positiveHeat(ops, isSource, h);
  if (!u.ok()) return u;
  R phi = solvePoisson(ops, divergenceOfUnitGradient(mesh, u.value), isSource);
  if (phi.ok() && !phi.value.allFinite()) return fail(StatusCode::SolverFailed, "non-finite distance");
  return phi;
}

}  // namespace

Result<Eigen::VectorXd> heatGeodesic(const PolyMesh& mesh, const Operators& ops,
                                     const std::vector<uint32_t>& sources) {
  const size_t n = mesh.vertexCount();
  if (sources.empty()) return fail(StatusCode::InvalidArgument, "no source vertices");
  if (size_t(ops.L.rows()) != n || size_t(ops.L.cols()) != n || size_t(ops.mass.size()) != n)
    return fail(StatusCode::InvalidArgument, "operators do not match the mesh (" + std::to_string(ops.L.rows()) +
                                                 " rows, " + std::to_string(n) + " vertices)");
  // A needle's operator is that of the tube shortened along itself (docs/method.md §2), while the heat method
  // measures the mesh as it is: the two would not agree, and the unshortened operator is singular.
  if (ops.needleAspect > 0)
    return fail(StatusCode::SolverFailed, "not computed on a needle (faces more than 1e5 times longer than wide)");
  std::vector<uint8_t> isSource(n, 0);
  for (uint32_t s : sources) {
    if (s >= n)
      return fail(StatusCode::InvalidArgument,
                  "source vertex " + std::to_string(s) + " out of range (" + std::to_string(n) + " vertices)");
    isSource[s] = 1;
  }
  try {
    return heatGeodesicUnchecked(mesh, ops, isSource);
  } catch (const std::exception& e) {
    return fail(StatusCode::Internal, std::string("exception: ") + e.what());
  } catch (...) {
    return fail(StatusCode::Internal, "unknown exception");
  }
}

Result<Eigen::VectorXd> geodesicFromRoot(const PolyMesh& tubeMesh, const Topology& topo, const Operators& ops,
                                         const Eigen::VectorXd& orientedField) {
  const Eigen::Index n = Eigen::Index(tubeMesh.vertexCount());
  if (orientedField.size() != n || n == 0)
    return fail(StatusCode::InvalidArgument, "field has " + std::to_string(orientedField.size()) + " values for " +
                                                 std::to_string(n) + " vertices");
  if (!orientedField.allFinite()) return fail(StatusCode::InvalidArgument, "field is not finite");
  std::vector<uint32_t> sources;
  if (!topo.boundaryLoops.empty()) {
    // The root end loop: lowest mean field value.
    double best = 0;
    for (const std::vector<uint32_t>& loop : topo.boundaryLoops) {
      if (loop.empty()) continue;
      double sum = 0;
      for (uint32_t v : loop) {
        if (Eigen::Index(v) >= n) return fail(StatusCode::InvalidArgument, "boundary loop vertex out of range");
        sum += orientedField[v];
      }
      const double mean = sum / double(loop.size());
      if (sources.empty() || mean < best) {
        best = mean;
        sources = loop;
      }
    }
  }
  if (sources.empty()) {
    // No boundary: the root pole.
    Eigen::Index lowest = 0;
    for (Eigen::Index v = 1; v < n; ++v)
      if (orientedField[v] < orientedField[lowest]) lowest = v;
    sources.push_back(uint32_t(lowest));
  }
  return heatGeodesic(tubeMesh, ops, sources);
}

}  // namespace hairtubes
