// Small geometric facts about polygon meshes, shared by every stage.
#include <algorithm>
#include <limits>

#include "hairtubes/chunked.h"
#include "hairtubes/mesh.h"

namespace hairtubes {

const char* toString(StatusCode code) {
  switch (code) {
    case StatusCode::Ok: return "ok";
    case StatusCode::InvalidArgument: return "invalid-argument";
    case StatusCode::ParseError: return "parse-error";
    case StatusCode::EmptyMesh: return "empty-mesh";
    case StatusCode::NonFinite: return "non-finite";
    case StatusCode::UnsupportedTopology: return "unsupported-topology";
    case StatusCode::NoValidField: return "no-valid-field";
    case StatusCode::SolverFailed: return "solver-failed";
    case StatusCode::ResourceLimit: return "resource-limit";
    case StatusCode::Internal: return "internal";
  }
  return "unknown";
}

void PolyMesh::addFace(const std::vector<uint32_t>& corners) {
  faceVerts.insert(faceVerts.end(), corners.begin(), corners.end());
  faceStart.push_back(static_cast<uint32_t>(faceVerts.size()));
}

Vec3 faceVectorArea(const PolyMesh& mesh, size_t f) {
  const uint32_t* v = mesh.face(f);
  const size_t n = mesh.faceSize(f);
  Vec3 a = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) a += mesh.positions[v[i]].cross(mesh.positions[v[(i + 1) % n]]);
  return 0.5 * a;
}

Vec3 faceCenter(const PolyMesh& mesh, size_t f) {
  const uint32_t* v = mesh.face(f);
  const size_t n = mesh.faceSize(f);
  Vec3 c = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) c += mesh.positions[v[i]];
  return c / double(n);
}

double boundingBoxDiagonal(const PolyMesh& mesh) {
  if (mesh.positions.empty()) return 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  forChunks(mesh.positions.size(), [&](size_t i) {
    const Vec3& p = mesh.positions[i];
    if (!p.allFinite()) return;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  });
  return (hi - lo).allFinite() ? (hi - lo).norm() : 0;
}

}  // namespace hairtubes
