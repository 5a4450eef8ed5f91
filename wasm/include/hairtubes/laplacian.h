// Polygon Laplace–Beltrami operator of de Goes, Butts & Desbrun 2020 (docs/method.md §2).
//
// Sign convention: L is positive semi-definite (L·1 = 0, xᵀLx ≥ 0). Mass is lumped: M_vv = Σ_{f∋v} A_f / n_f.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

// Local n×n Laplacian of one polygon: L_f = A_f GᵀG + λ (D − E G)ᵀ(D − E G). `corners` is n×3 (rows are
// the face's vertex positions in face order). For triangles it is the cotan stencil for every λ.
Eigen::MatrixXd localLaplacian(const Eigen::MatrixX3d& corners, double lambda);

struct Operators {
  Eigen::SparseMatrix<double> L;   // #V×#V, symmetric (symmetrized ½(L+Lᵀ) after assembly), PSD
  Eigen::VectorXd mass;            // #V lumped mass (diagonal of M)
  double lambda = 1.5;
  // A needle (docs/method.md §2): its median face aspect (longest edge² / area) when above 1e5, else 0. Its faces
  // were shortened along their longest edge to the aspect needleFaceAspect before L and M were built.
  double needleAspect = 0, needleFaceAspect = 0;
};

// Assemble over every face of the mesh. Faces are assumed non-degenerate (cleanMesh drops the rest). A needle's
// faces are shortened first (above).
Operators buildOperators(const PolyMesh& mesh, double lambda = 1.5);

}  // namespace hairtubes
