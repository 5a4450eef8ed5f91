// One job: the operators of the whole clean mesh in Matrix Market format (L or the lumped M), and the map from
// file vertex to matrix row that goes with them (the CLI's `laplacian` command).
#include <nlohmann/json.hpp>

#include <sstream>

#include "pipeline_state.h"

namespace hairtubes {

std::string Pipeline::matrixMarket(bool mass) const {
  const Impl& m = *impl_;
  if (!m.hasMesh) return {};
  // Over the whole clean mesh (tubes are disjoint, so this is the block-diagonal of the per-tube operators).
  PolyMesh finite = m.clean.mesh;
  Operators ops = buildOperators(finite, m.params.field.lambda);
  std::ostringstream out;
  out.precision(17);
  const Eigen::Index n = ops.L.rows();
  out << "%%MatrixMarket matrix coordinate real symmetric\n";
  out << "% hairtubes " << (mass ? "lumped mass M" : "Laplacian L (PSD)") << ", lambda = " << ops.lambda << "\n";
  if (mass) {
    out << n << " " << n << " " << n << "\n";
    for (Eigen::Index i = 0; i < n; ++i) out << i + 1 << " " << i + 1 << " " << ops.mass[i] << "\n";
    return out.str();
  }
  size_t nnz = 0;
  for (Eigen::Index c = 0; c < ops.L.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(ops.L, c); it; ++it) nnz += it.row() >= it.col();
  }
  out << n << " " << n << " " << nnz << "\n";
  for (Eigen::Index c = 0; c < ops.L.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(ops.L, c); it; ++it) {
      if (it.row() >= it.col()) out << it.row() + 1 << " " << it.col() + 1 << " " << it.value() << "\n";
    }
  }
  return out.str();
}

std::string Pipeline::fileVertexMapJson() const {
  return nlohmann::json{{"fileToRow", impl_->clean.fileToClean}}.dump();
}

}  // namespace hairtubes
