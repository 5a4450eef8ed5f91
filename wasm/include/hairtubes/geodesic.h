// Geodesic distance by the heat method (Crane, Weischedel & Wardetzky 2013) on the polygon operators of
// docs/method.md §2, for the education mode's Figure 3 (docs/method.md §12, beyond the paper).
//
//   1. heat:    (M + tL) u = M·1_sources (one backward-Euler step from u₀ = 1 on the sources), t = h̄²
//               with h̄ the mean edge length
//   2. field:   X_f = −G_f u / |G_f u| per face (G_f the de Goes et al. polygon gradient, the one inside L)
//   3. Poisson: L φ = b, b_v = Σ_f A_f (G_fᵀ X_f)_v, with φ = 0 held on the sources (the reduced system)
//
// L = Σ_f A_f G_fᵀG_f + λ·(stabilization), so step 3 is exactly the normal equations of
// min Σ_f A_f |G_f φ − X_f|² + λ·(the same stabilization) subject to φ = 0 on the sources: the divergence is
// the gradient's adjoint. Two departures from docs/method.md §12, both measured (geodesic.cpp says why): φ is held at 0
// on every source rather than fixed at one vertex and shifted, and when the heat is not positive everywhere
// (λ-stabilized L is not an M-matrix) t is doubled until it is.
//
// Accuracy (tests/cpp/geodesic_test.cpp): exact up to rounding on cylinders and from a grid's edge; within 2–5 %
// (max) and 0.5–2 % (mean) of a fine-mesh reference on bent, tapered, twisted 24×96 tubes. From a point source
// on a quad grid the λ = 1.5 heat kernel is anisotropic (up to 33 % short along the grid axes; 5.5 % on
// triangles). Cost: two or three sparse LDLᵀ factorizations, ~3–6 ms natively for a 2,304-vertex tube.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hairtubes/laplacian.h"
#include "hairtubes/mesh.h"
#include "hairtubes/status.h"

namespace hairtubes {

// Distance per vertex from the source set, in mesh units; exactly 0 on the sources. `ops` must be
// buildOperators(mesh, λ) for the same mesh (any λ; pass the pipeline's). Every vertex must share a connected
// component with some source. Fails with InvalidArgument (no sources, a source out of range, ops of another
// size, a component without a source, zero edge length), SolverFailed (a factorization failed, the heat stayed
// non-positive somewhere up to t = 256 h̄², or the result is not finite) or Internal (an exception); never throws.
Result<Eigen::VectorXd> heatGeodesic(const PolyMesh& mesh, const Operators& ops,
                                     const std::vector<uint32_t>& sources);

// Distance from the root of one tube: the sources are the boundary loop whose mean `orientedField` value is
// lowest (the root end loop; first loop on a tie) when the tube has boundary loops, else the single vertex with
// the lowest field value (the root pole; lowest index on a tie). `orientedField` is the oriented field of
// field.h (value 0 at the root), one value per vertex.
Result<Eigen::VectorXd> geodesicFromRoot(const PolyMesh& tubeMesh, const Topology& topo, const Operators& ops,
                                         const Eigen::VectorXd& orientedField);

}  // namespace hairtubes
