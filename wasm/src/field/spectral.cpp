// The scalar fields along a tube (docs/method.md §3): the smallest Laplace–Beltrami eigenpairs of L x = μ M x
// (Spectra shift-invert Lanczos on a SimplicialLDLT factor of L − σM, or a dense solve for small pieces)
// and the harmonic field between two boundary loops.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's tridiagonalization; keep our build clean.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Spectra/SymGEigsShiftSolver.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "hairtubes/spectral.h"

namespace hairtubes {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Ldlt = Eigen::SimplicialLDLT<SpMat, Eigen::Lower>;

// LDLᵀ solvers whose symbolic analysis (AMD ordering, elimination tree, column counts) is kept for the sparsity
// pattern it was made for: the tubes of a groom are often one topology repeated (the benchmark, cards, a
// stylised cap), and a new system of a known pattern then only needs its numeric factorization. factorize() after
// a kept analyzePattern() is exactly what compute() does, so the result is the same to the bit. A few patterns,
// most recent first; the exact pattern is compared, not only its hash.
class PatternSolvers {
 public:
  Ldlt& factorized(const SpMat& A) {
    const uint64_t h = patternHash(A);
    auto it = std::find_if(entries_.begin(), entries_.end(), [&](const std::unique_ptr<Entry>& e) {
      return e->hash == h && e->rows == A.rows() && samePattern(e->outer, e->inner, A);
    });
    if (it == entries_.end()) {
      auto e = std::make_unique<Entry>();
      e->hash = h;
      e->rows = A.rows();
      e->outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
      e->inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
      e->ldlt.analyzePattern(A);
      if (entries_.size() >= kEntries) entries_.pop_back();
      entries_.insert(entries_.begin(), std::move(e));
    } else {
      std::rotate(entries_.begin(), it, it + 1);
    }
    Ldlt& ldlt = entries_.front()->ldlt;
    ldlt.factorize(A);
    return ldlt;
  }

 private:
  static constexpr size_t kEntries = 4;
  struct Entry {
    uint64_t hash = 0;
    Eigen::Index rows = 0;
    std::vector<int> outer, inner;
    Ldlt ldlt;
  };
  static uint64_t patternHash(const SpMat& A) {
    uint64_t h = 0xcbf29ce484222325ull ^ uint64_t(A.rows());
    auto mix = [&h](int v) { h = (h ^ uint64_t(uint32_t(v))) * 0x100000001b3ull; };
    for (Eigen::Index j = 0; j <= A.outerSize(); ++j) mix(A.outerIndexPtr()[j]);
    for (Eigen::Index k = 0; k < A.nonZeros(); ++k) mix(A.innerIndexPtr()[k]);
    return h;
  }
  static bool samePattern(const std::vector<int>& outer, const std::vector<int>& inner, const SpMat& A) {
    return outer.size() == size_t(A.outerSize()) + 1 && inner.size() == size_t(A.nonZeros()) &&
           std::equal(outer.begin(), outer.end(), A.outerIndexPtr()) &&
           std::equal(inner.begin(), inner.end(), A.innerIndexPtr());
  }
  std::vector<std::unique_ptr<Entry>> entries_;
};

// One per thread (a worker's core is single-threaded; native tests may run pipelines on several threads).
PatternSolvers& harmonicSolvers() {
  thread_local PatternSolvers solvers;
  return solvers;
}

// y = (L − σM)⁻¹ x through a sparse LDLᵀ factor: the interface SymGEigsShiftSolver's ShiftInvert mode needs
// (rows, cols, set_shift, perform_op). docs/method.md §13 measured it ~3× faster than Spectra's SparseLU default.
class LdltShiftInvert {
 public:
  using Scalar = double;
  LdltShiftInvert(const SpMat& L, const Eigen::VectorXd& mass) : L_(L), mass_(mass) {}
  Eigen::Index rows() const { return L_.rows(); }
  Eigen::Index cols() const { return L_.cols(); }

  // Spectra calls this from its constructor; a failure cannot return a status from here, so it throws and
  // smallestEigenpairs turns it into SolverFailed.
  void set_shift(double sigma) {
    SpMat A = L_;
    for (Eigen::Index v = 0; v < A.rows(); ++v) A.coeffRef(v, v) -= sigma * mass_[v];
    ldlt_.compute(A);
    if (ldlt_.info() != Eigen::Success) throw std::runtime_error("LDLT factorization of L - sigma M failed");
    diag_ = ldlt_.vectorD();  // (returned by value)
    if (!(diag_.minCoeff() > 0)) throw std::runtime_error("L - sigma M is not positive definite");
    work_.resize(A.rows());
  }

  // y = P⁻¹ L⁻ᵀ D⁻¹ L⁻¹ P x, written out on the factor's CSC arrays: the same arithmetic as
  // SimplicialLDLT::solve, but without its temporaries and expression overhead (the solves are about half of
  // the eigen solve's time).
  void perform_op(const double* x, double* y) const {
    const Eigen::Index n = rows();
    const auto& Lm = ldlt_.matrixL().nestedExpression();  // strictly lower, unit diagonal implied
    const int* colStart = Lm.outerIndexPtr();
    const int* row = Lm.innerIndexPtr();
    const double* val = Lm.valuePtr();
    const int* perm = ldlt_.permutationP().indices().data();
    const double* d = diag_.data();
    double* t = work_.data();
    for (Eigen::Index i = 0; i < n; ++i) t[perm[i]] = x[i];
    for (Eigen::Index j = 0; j < n; ++j) {
      const double tj = t[j];
      for (int p = colStart[j]; p < colStart[j + 1]; ++p) t[row[p]] -= val[p] * tj;
    }
    for (Eigen::Index j = 0; j < n; ++j) t[j] /= d[j];
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      double s = t[j];
      for (int p = colStart[j]; p < colStart[j + 1]; ++p) s -= val[p] * t[row[p]];
      t[j] = s;
    }
    for (Eigen::Index i = 0; i < n; ++i) y[i] = t[perm[i]];
  }

 private:
  const SpMat& L_;
  const Eigen::VectorXd& mass_;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt_;
  Eigen::VectorXd diag_;
  mutable Eigen::VectorXd work_;
};

// y = M x for the lumped (diagonal) mass: the B operator of the generalized problem (B-inner products).
class DiagonalMassProd {
 public:
  using Scalar = double;
  explicit DiagonalMassProd(const Eigen::VectorXd& mass) : mass_(mass) {}
  Eigen::Index rows() const { return mass_.size(); }
  Eigen::Index cols() const { return mass_.size(); }
  void perform_op(const double* x, double* y) const {
    for (Eigen::Index i = 0; i < mass_.size(); ++i) y[i] = mass_[i] * x[i];
  }

 private:
  const Eigen::VectorXd& mass_;
};

// Canonical sign (spectral.h): the lowest-index entry with |x_v| > ½·max|x| is positive. A threshold rather
// than the argmax keeps the choice stable when two entries tie for the maximum up to rounding.
void canonicalSign(Eigen::Ref<Eigen::VectorXd> x) {
  const double half = 0.5 * x.cwiseAbs().maxCoeff();
  for (Eigen::Index v = 0; v < x.size(); ++v) {
    if (std::abs(x[v]) > half) {
      if (x[v] < 0) x = -x;
      return;
    }
  }
}

// M-normalize and sign every column.
void finishVectors(Eigen::MatrixXd& X, const Eigen::VectorXd& mass) {
  for (Eigen::Index k = 0; k < X.cols(); ++k) {
    const double nrm = std::sqrt(X.col(k).cwiseAbs2().dot(mass));
    if (nrm > 0) X.col(k) /= nrm;
    canonicalSign(X.col(k));
  }
}

Result<Eigenpairs> denseSolve(const Operators& ops, int nev) {
  // With a diagonal M the generalized problem is the standard one for S = M^{-1/2} L M^{-1/2}, x = M^{-1/2} y
  // (what GeneralizedSelfAdjointEigenSolver does after its Cholesky of M, without the Cholesky).
  const Eigen::VectorXd isq = ops.mass.cwiseSqrt().cwiseInverse();
  Eigen::MatrixXd S = isq.asDiagonal() * Eigen::MatrixXd(ops.L) * isq.asDiagonal();
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  if (es.info() != Eigen::Success)
    return Result<Eigenpairs>::failure(Status::error(StatusCode::SolverFailed, "dense eigen solve did not converge"));
  Eigenpairs out;
  out.dense = true;
  out.values = es.eigenvalues().head(nev);  // Eigen returns them ascending
  out.vectors = isq.asDiagonal() * es.eigenvectors().leftCols(nev);
  finishVectors(out.vectors, ops.mass);
  return Result<Eigenpairs>::success(std::move(out));
}

// Breadth-first hop distance from `source` over L's pattern, for the vertices of its component.
int bfs(const SpMat& L, int source, std::vector<int>& dist, std::vector<int>& queue) {
  queue.clear();
  queue.push_back(source);
  dist[size_t(source)] = 0;
  int last = source;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int v = queue[q];
    last = v;
    for (SpMat::InnerIterator it(L, v); it; ++it) {
      if (dist[size_t(it.row())] < 0) {
        dist[size_t(it.row())] = dist[size_t(v)] + 1;
        queue.push_back(int(it.row()));
      }
    }
  }
  return last;  // a farthest vertex
}

// A smooth, deterministic Lanczos start vector. The wanted eigenvectors are the lowest-frequency modes
// (on a tube: the constant, then cos(kπs/ℓ) along it), so the start vector is a low-order polynomial of the
// hop distance s from one extremity of each component (found by a double sweep): 1, s and s² project
// strongly on those modes and weakly on the rest, which saves Lanczos steps compared with Spectra's random
// default. A small index hash keeps it from being orthogonal to any mode on symmetric meshes. Integer
// arithmetic and +−×÷ only, so native and wasm agree bitwise.
Eigen::VectorXd startVector(const SpMat& L) {
  const Eigen::Index n = L.rows();
  Eigen::VectorXd v(n);
  std::vector<int> dist(size_t(n), -1), seen(size_t(n), -1), queue;
  queue.reserve(size_t(n));
  for (Eigen::Index root = 0; root < n; ++root) {
    if (seen[size_t(root)] >= 0) continue;
    const int far = bfs(L, int(root), seen, queue);  // marks the component as seen
    for (int u : queue) dist[size_t(u)] = -1;
    bfs(L, far, dist, queue);
    int maxd = 1;
    for (int u : queue) maxd = std::max(maxd, dist[size_t(u)]);
    for (int u : queue) {
      const double t = double(dist[size_t(u)]) / double(maxd) - 0.5;
      const uint32_t h = uint32_t(u) * 2654435761u;  // Knuth multiplicative hash, mapped to [−½, ½)
      const double noise = double(h >> 8) * (1.0 / 16777216.0) - 0.5;
      v[u] = 1.0 + t + 0.7 * t * t + 0.01 * noise;
    }
  }
  return v;
}

}  // namespace

namespace detail {
// Knobs of the sparse path, exposed (undeclared in the public header) only for measurements.
struct EigenTuning {
  double sigmaScale = 0.1;                 // σ = −sigmaScale · 4π / area
  int ncv = 0;                             // 0: min(n, max(2·nev+1, 20)) (docs/method.md §3)
  const Eigen::VectorXd* start = nullptr;  // Lanczos start vector, else startVector()
  int* operations = nullptr;               // out: number of operator applications
};
Result<Eigenpairs> smallestEigenpairsTuned(const Operators& ops, int nev, int denseBelow, const EigenTuning& t);
}  // namespace detail

Result<Eigenpairs> smallestEigenpairs(const Operators& ops, int nev, int denseBelow) {
  return detail::smallestEigenpairsTuned(ops, nev, denseBelow, detail::EigenTuning{});
}

Result<Eigenpairs> detail::smallestEigenpairsTuned(const Operators& ops, int nev, int denseBelow,
                                                   const EigenTuning& tuning) {
  const Eigen::VectorXd* start = tuning.start;
  using R = Result<Eigenpairs>;
  const Eigen::Index n = ops.L.rows();
  if (n == 0 || ops.L.cols() != n || ops.mass.size() != n)
    return R::failure(Status::error(StatusCode::InvalidArgument, "operators are empty or of mismatched size"));
  if (nev < 1) return R::failure(Status::error(StatusCode::InvalidArgument, "nev must be at least 1"));
  if (!(ops.mass.minCoeff() > 0) || !ops.mass.allFinite())
    return R::failure(Status::error(StatusCode::InvalidArgument, "mass must be positive and finite"));
  // A piece with fewer vertices than nev has only #V pairs: return them all.
  nev = int(std::min<Eigen::Index>(nev, n));

  try {
    if (n < denseBelow || nev >= n - 1) return denseSolve(ops, nev);

    const int ncv = tuning.ncv > 0 ? int(std::min<Eigen::Index>(n, tuning.ncv))
                                   : int(std::min<Eigen::Index>(n, std::max(2 * nev + 1, 20)));
    // σ must be < 0: L is singular (the constant mode), so σ = 0 makes L − σM singular and the shift-invert
    // product meaningless (docs/method.md §3). Its scale: Weyl's law gives μ_k ≈ 4πk / area, so σ = −0.1·4π/area
    // sits a little below μ₁ on tubes of any size and resolution. A fraction of diag(L)/diag(M) (≈ 1/h², the
    // top of the spectrum) would grow with resolution and land above μ₁…μ₄, compressing the transformed
    // values 1/(μ − σ). Measured on a 24×96 tube: 0.01–0.3 × 4π/area all converge in one Lanczos pass.
    const double area = ops.mass.sum();
    const double sigma = -tuning.sigmaScale * 4.0 * 3.14159265358979323846 / area;

    LdltShiftInvert op(ops.L, ops.mass);
    DiagonalMassProd bop(ops.mass);
    Spectra::SymGEigsShiftSolver<LdltShiftInvert, DiagonalMassProd, Spectra::GEigsMode::ShiftInvert> solver(
        op, bop, nev, ncv, sigma);
    Eigen::VectorXd v0 = start ? *start : startVector(ops.L);
    solver.init(v0.data());
    solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10, Spectra::SortRule::SmallestAlge);
    if (solver.info() != Spectra::CompInfo::Successful)
      return R::failure(Status::error(StatusCode::SolverFailed,
                                      "eigen solve did not converge (" + std::to_string(solver.num_iterations()) +
                                          " restarts, nev " + std::to_string(nev) + ", ncv " +
                                          std::to_string(ncv) + ")"));
    Eigenpairs out;
    out.values = solver.eigenvalues();
    out.vectors = solver.eigenvectors();
    out.iterations = int(solver.num_iterations());
    if (tuning.operations) *tuning.operations = int(solver.num_operations());
    if (out.values.size() != nev || !out.values.allFinite() || !out.vectors.allFinite())
      return R::failure(Status::error(StatusCode::SolverFailed, "eigen solve returned too few or non-finite pairs"));
    finishVectors(out.vectors, ops.mass);
    return R::success(std::move(out));
  } catch (const std::exception& e) {
    return R::failure(Status::error(StatusCode::SolverFailed, std::string("eigen solve: ") + e.what()));
  } catch (...) {
    return R::failure(Status::error(StatusCode::SolverFailed, "eigen solve: unknown exception"));
  }
}

Result<Eigen::VectorXd> harmonicField(const Operators& ops, const std::vector<uint32_t>& zeroLoop,
                                      const std::vector<uint32_t>& oneLoop) {
  using R = Result<Eigen::VectorXd>;
  const Eigen::Index n = ops.L.rows();
  if (zeroLoop.empty() || oneLoop.empty())
    return R::failure(Status::error(StatusCode::InvalidArgument, "harmonic field needs two non-empty loops"));
  // role: 0 free, 1 on the zero loop, 2 on the one loop.
  std::vector<uint8_t> role(size_t(n), 0);
  for (uint32_t v : zeroLoop) {
    if (size_t(v) >= size_t(n)) return R::failure(Status::error(StatusCode::InvalidArgument, "loop vertex out of range"));
    role[v] = 1;
  }
  for (uint32_t v : oneLoop) {
    if (size_t(v) >= size_t(n)) return R::failure(Status::error(StatusCode::InvalidArgument, "loop vertex out of range"));
    if (role[v] == 1)
      return R::failure(Status::error(StatusCode::InvalidArgument,
                                      "loops overlap at vertex " + std::to_string(v)));
    role[v] = 2;
  }
  std::vector<int> freeIndex(size_t(n), -1);
  int nfree = 0;
  for (Eigen::Index v = 0; v < n; ++v)
    if (role[v] == 0) freeIndex[v] = nfree++;

  Eigen::VectorXd u(n);
  for (Eigen::Index v = 0; v < n; ++v) u[v] = role[v] == 2 ? 1.0 : 0.0;
  if (nfree == 0) return R::success(std::move(u));

  try {
    // Reduced system L_II u_I = −L_IB u_B; u_B is 1 on the one loop and 0 elsewhere, so the right-hand side
    // is minus the row sums of L over one-loop columns.
    std::vector<Eigen::Triplet<double, int>> trip;
    trip.reserve(size_t(ops.L.nonZeros()));
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nfree);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (SpMat::InnerIterator it(ops.L, j); it; ++it) {
        const int fi = freeIndex[it.row()];
        if (fi < 0) continue;
        if (role[j] == 0) {
          if (it.row() >= j) trip.emplace_back(fi, freeIndex[j], it.value());  // lower triangle suffices
        } else if (role[j] == 2) {
          rhs[fi] -= it.value();
        }
      }
    }
    SpMat A(nfree, nfree);
    A.setFromTriplets(trip.begin(), trip.end());
    A.makeCompressed();
    const Ldlt& ldlt = harmonicSolvers().factorized(A);
    if (ldlt.info() != Eigen::Success)
      return R::failure(Status::error(StatusCode::SolverFailed, "harmonic field: factorization failed"));
    // A free region that touches neither loop makes L_II singular (a zero pivot): report, do not return NaN.
    const Eigen::VectorXd& d = ldlt.vectorD();
    if (!(d.minCoeff() > 1e-14 * d.cwiseAbs().maxCoeff()))
      return R::failure(Status::error(StatusCode::SolverFailed,
                                      "harmonic field: system is singular (vertices not connected to a loop)"));
    const Eigen::VectorXd uI = ldlt.solve(rhs);
    if (!uI.allFinite())
      return R::failure(Status::error(StatusCode::SolverFailed, "harmonic field: non-finite solution"));
    for (Eigen::Index v = 0; v < n; ++v) {
      // Maximum principle: values lie in [0,1]; clamp rounding excursions (and the rare obtuse-angle
      // overshoot, since the polygon Laplacian is not an M-matrix in general).
      if (freeIndex[v] >= 0) u[v] = std::min(1.0, std::max(0.0, uI[freeIndex[v]]));
    }
    return R::success(std::move(u));
  } catch (const std::exception& e) {
    return R::failure(Status::error(StatusCode::SolverFailed, std::string("harmonic field: ") + e.what()));
  }
}

}  // namespace hairtubes
