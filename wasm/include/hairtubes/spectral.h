// The scalar fields along a tube (docs/method.md §3): low Laplace–Beltrami eigenpairs and the harmonic field.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hairtubes/laplacian.h"
#include "hairtubes/status.h"

namespace hairtubes {

struct Eigenpairs {
  Eigen::VectorXd values;   // ascending, values[0] ≈ 0 (the constant mode)
  Eigen::MatrixXd vectors;  // #V × nev, M-orthonormal columns, each with a canonical sign (see below)
  int iterations = 0;       // restarts reported by Spectra (0 for the dense path)
  bool dense = false;       // true when solved densely (small meshes)
};

// The `nev` smallest pairs of L x = μ M x. Spectra shift-invert with σ < 0 (σ = 0 fails silently),
// ncv = min(n, max(2·nev+1, 20)), sorted ascending; below `denseBelow` vertices (or when nev ≥ n − 1) a
// dense generalized solve. Canonical sign: the lowest-index entry with |x_v| > ½·max|x| is positive, so
// native and wasm agree. Returns SolverFailed (never throws) when the solve does not converge.
Result<Eigenpairs> smallestEigenpairs(const Operators& ops, int nev = 5, int denseBelow = 40);

// Solve L u = 0 with u = 0 on `zeroLoop` vertices and u = 1 on `oneLoop` vertices (one sparse SPD solve
// on the free vertices). Values lie in [0,1] by the maximum principle.
Result<Eigen::VectorXd> harmonicField(const Operators& ops, const std::vector<uint32_t>& zeroLoop,
                                      const std::vector<uint32_t>& oneLoop);

}  // namespace hairtubes
