// Tubes are the connected components of the clean mesh (docs/method.md, Terms and §1), and their validation reports.
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

namespace {

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

std::string plural(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::vector<Tube> splitTubes(const CleanMesh& clean) {
  const PolyMesh& m = clean.mesh;
  const size_t nv = m.vertexCount(), nf = m.faceCount();
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* v = m.face(f);
    const uint32_t a = findRoot(parent, v[0]);
    for (size_t i = 1; i < m.faceSize(f); ++i) {
      const uint32_t b = findRoot(parent, v[i]);
      if (a != b) parent[b] = a;
    }
  }
  // Tube ids in order of each component's first clean face; local vertices in order of first appearance.
  std::vector<int> rootTube(nv, -1);
  std::vector<int32_t> local(nv, -1);
  std::vector<Tube> tubes;
  const bool hasUV = !m.cornerUV.empty(), hasColor = !m.vertexColor.empty();
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t root = findRoot(parent, m.face(f)[0]);
    if (rootTube[root] < 0) {
      rootTube[root] = int(tubes.size());
      tubes.emplace_back();
      tubes.back().id = rootTube[root];
    }
    Tube& t = tubes[size_t(rootTube[root])];
    for (uint32_t c = m.faceStart[f]; c < m.faceStart[f + 1]; ++c) {
      const uint32_t v = m.faceVerts[c];
      if (local[v] < 0) {
        local[v] = int32_t(t.cleanVertex.size());
        t.cleanVertex.push_back(v);
        t.mesh.positions.push_back(m.positions[v]);
        if (hasColor) t.mesh.vertexColor.push_back(m.vertexColor[v]);
        if (v < clean.nonFinite.size() && clean.nonFinite[v]) t.hasNonFinite = true;
      }
      t.mesh.faceVerts.push_back(uint32_t(local[v]));
      if (hasUV) t.mesh.cornerUV.push_back(m.cornerUV[c]);
    }
    t.mesh.faceStart.push_back(uint32_t(t.mesh.faceVerts.size()));
    t.cleanFace.push_back(uint32_t(f));
  }
  return tubes;
}

size_t triangulateLargeFaces(Tube& tube, const std::vector<uint32_t>& cleanFaceToFile, size_t maxCorners) {
  const PolyMesh& m = tube.mesh;
  size_t split = 0, first = 0;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    if (m.faceSize(f) <= maxCorners) continue;
    if (split++ == 0) first = f;
  }
  if (split == 0) return 0;
  const bool hasUV = !m.cornerUV.empty();
  PolyMesh out;
  out.positions = m.positions;
  out.vertexColor = m.vertexColor;
  out.warnings = m.warnings;
  std::vector<uint32_t> cleanFace;
  auto corner = [&](uint32_t c) {
    out.faceVerts.push_back(m.faceVerts[c]);
    if (hasUV) out.cornerUV.push_back(m.cornerUV[c]);
  };
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t b = m.faceStart[f], n = uint32_t(m.faceSize(f));
    if (n <= maxCorners) {
      for (uint32_t c = b; c < b + n; ++c) corner(c);
      out.faceStart.push_back(uint32_t(out.faceVerts.size()));
      cleanFace.push_back(tube.cleanFace[f]);
      continue;
    }
    // Balanced: the triangle (0, n/3, 2n/3), then each chain of corners i..j closed by (i, (i+j)/2, j). The dual
    // tree is log n deep, so a level set crosses O(log n) triangles (a fan or a strip: O(n) each, and 100 levels
    // of a 100,000-gon took 10 s). Corners in the polygon's order keep its orientation.
    auto triangle = [&](uint32_t i, uint32_t j, uint32_t k) {
      corner(b + i), corner(b + j), corner(b + k % n);
      out.faceStart.push_back(uint32_t(out.faceVerts.size()));
      cleanFace.push_back(tube.cleanFace[f]);
    };
    const uint32_t third = n / 3, twoThirds = n - (n - third) / 2;
    triangle(0, third, twoThirds);
    std::vector<std::pair<uint32_t, uint32_t>> chains = {{twoThirds, n}, {third, twoThirds}, {0, third}};
    while (!chains.empty()) {
      const auto [i, j] = chains.back();
      chains.pop_back();
      if (j - i < 2) continue;
      const uint32_t mid = i + (j - i) / 2;
      triangle(i, mid, j);
      chains.push_back({mid, j});
      chains.push_back({i, mid});
    }
  }
  const uint32_t fileFace = tube.cleanFace[first] < cleanFaceToFile.size() ? cleanFaceToFile[tube.cleanFace[first]] : 0;
  const std::string corners = std::to_string(m.faceSize(first)) + " corners";
  tube.warnings.push_back(
      split == 1 ? "file face " + std::to_string(fileFace) + " (" + corners + ") split into " +
                       std::to_string(m.faceSize(first) - 2) + " triangles: faces of more than " +
                       std::to_string(maxCorners) + " corners are triangulated first"
                 : std::to_string(split) + " faces of more than " + std::to_string(maxCorners) +
                       " corners split into triangles (first: file face " + std::to_string(fileFace) + ", " +
                       corners + ")");
  tube.mesh = std::move(out);
  tube.cleanFace = std::move(cleanFace);
  return split;
}

TubeReport validateTube(const Tube& tube, const Topology& topo) {
  TubeReport r;
  r.id = tube.id;
  r.vertices = tube.mesh.vertexCount();
  r.faces = tube.mesh.faceCount();
  for (size_t f = 0; f < r.faces; ++f) ++r.faceSizes[int(tube.mesh.faceSize(f))];
  for (const auto& loop : topo.boundaryLoops) r.boundaryLoopSizes.push_back(loop.size());
  r.nonManifoldEdges = topo.nonManifoldEdges;
  r.nonManifoldVertices = topo.nonManifoldVertices;
  r.euler = topo.euler;
  r.genus = topo.genus;
  r.nonFinite = tube.hasNonFinite;
  r.warnings = tube.warnings;
  if (r.nonFinite) {
    size_t n = 0;
    for (const Vec3& p : tube.mesh.positions) n += p.allFinite() ? 0 : 1;
    r.warnings.push_back(plural(n, "vertex", "vertices") + " with non-finite coordinates");
  }
  if (topo.nonManifoldEdges > 0) r.warnings.push_back(plural(topo.nonManifoldEdges, "non-manifold edge", "non-manifold edges"));
  if (topo.nonManifoldVertices > 0)
    r.warnings.push_back(plural(topo.nonManifoldVertices, "non-manifold vertex", "non-manifold vertices"));
  if (topo.inconsistentOrientation > 0)
    r.warnings.push_back(plural(topo.inconsistentOrientation, "edge", "edges") + " with inconsistent face orientation");
  if (topo.manifold() && topo.genus < 0) r.warnings.push_back("not an orientable surface (Euler characteristic " +
                                                              std::to_string(topo.euler) + ")");
  if (topo.manifold() && topo.genus > 0)
    r.warnings.push_back("genus " + std::to_string(topo.genus) + " (handles)");
  if (topo.boundaryLoops.size() > 2)
    r.warnings.push_back(std::to_string(topo.boundaryLoops.size()) + " boundary loops (branching?)");
  return r;
}

}  // namespace hairtubes
