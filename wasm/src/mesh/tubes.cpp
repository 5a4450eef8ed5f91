// Tubes are the connected components of the clean mesh (docs/method.md, Terms and §1), and their validation reports.
#include <algorithm>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "hairtubes/chunked.h"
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
  forChunks(nf, [&](size_t f) {
    const uint32_t* v = m.face(f);
    const uint32_t a = findRoot(parent, v[0]);
    for (size_t i = 1; i < m.faceSize(f); ++i) {
      const uint32_t b = findRoot(parent, v[i]);
      if (a != b) parent[b] = a;
    }
  });
  // Tube ids in order of each component's first clean face; local vertices in order of first appearance.
  std::vector<int> rootTube(nv, -1);
  std::vector<int32_t> local(nv, -1);
  std::vector<Tube> tubes;
  const bool hasUV = !m.cornerUV.empty(), hasColor = !m.vertexColor.empty();
  // Each face's tube first, and each tube's sizes, so its arrays are allocated once.
  std::vector<uint32_t> faceTube(nf);
  struct Size { size_t faces = 0, corners = 0, vertices = 0; };
  std::vector<Size> sizes;
  forChunks(nf, [&](size_t f) {
    const uint32_t root = findRoot(parent, m.face(f)[0]);
    if (rootTube[root] < 0) {
      rootTube[root] = int(sizes.size());
      sizes.emplace_back();
    }
    faceTube[f] = uint32_t(rootTube[root]);
    sizes[faceTube[f]].faces++;
    sizes[faceTube[f]].corners += m.faceSize(f);
  });
  forChunks(nv, [&](size_t v) {
    const int tube = rootTube[findRoot(parent, uint32_t(v))];
    if (tube >= 0) sizes[size_t(tube)].vertices++;
  });
  tubes.resize(sizes.size());
  for (size_t i = 0; i < tubes.size(); ++i) {
    Tube& t = tubes[i];
    t.id = int(i);
    t.mesh.faceStart.reserve(sizes[i].faces + 1);
    t.cleanFace.reserve(sizes[i].faces);
    t.mesh.faceVerts.reserve(sizes[i].corners);
    if (hasUV) t.mesh.cornerUV.reserve(sizes[i].corners);
    t.cleanVertex.reserve(sizes[i].vertices);
    t.mesh.positions.reserve(sizes[i].vertices);
    if (hasColor) t.mesh.vertexColor.reserve(sizes[i].vertices);
  }
  forChunks(nf, [&](size_t f) {
    Tube& t = tubes[faceTube[f]];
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
  });
  return tubes;
}

namespace {

// One large face as rings of added vertices and a fan (mesh.h): appends its vertices to `clean`, its triangles'
// corners to faceVerts/cornerUV/faceStart, and returns how many vertices it added.
size_t fillLargeFace(CleanMesh& clean, const std::vector<uint32_t>& corners, const std::vector<Vec2>& uvs,
                     std::vector<uint32_t>& faceVerts, std::vector<Vec2>& cornerUV, std::vector<uint32_t>& faceStart) {
  PolyMesh& m = clean.mesh;
  const size_t n = corners.size();
  const bool hasUV = !uvs.empty(), hasColor = !m.vertexColor.empty();
  Vec3 centre = Vec3::Zero(), colour = Vec3::Zero();
  Vec2 uvCentre = Vec2::Zero();
  for (size_t i = 0; i < n; ++i) {
    centre += m.positions[corners[i]] / double(n);
    if (hasColor) colour += m.vertexColor[corners[i]] / double(n);
    if (hasUV) uvCentre += uvs[i] / double(n);
  }
  double radius = 0, perimeter = 0;
  for (size_t i = 0; i < n; ++i) {
    radius += (m.positions[corners[i]] - centre).norm() / double(n);
    perimeter += (m.positions[corners[(i + 1) % n]] - m.positions[corners[i]]).norm();
  }
  const size_t before = m.positions.size();
  // A vertex at `scale` from the centre towards corner `src`: position, UV and colour alike.
  struct RingVertex { uint32_t v; Vec2 uv; size_t src; };
  auto added = [&](size_t src, double scale) {
    const Vec3 p = centre + scale * (m.positions[corners[src]] - centre);
    m.positions.push_back(p);
    if (hasColor) m.vertexColor.push_back(colour + scale * (m.vertexColor[corners[src]] - colour));
    clean.nonFinite.push_back(p.allFinite() ? 0 : 1);
    clean.cleanToFile.push_back(kNoFileVertex);
    return RingVertex{uint32_t(m.positions.size() - 1), uvCentre + scale * ((hasUV ? uvs[src] : uvCentre) - uvCentre), src};
  };
  auto triangle = [&](const RingVertex& a, const RingVertex& b, const RingVertex& c) {
    for (const RingVertex* r : {&a, &b, &c}) {
      faceVerts.push_back(r->v);
      if (hasUV) cornerUV.push_back(r->uv);
    }
    faceStart.push_back(uint32_t(faceVerts.size()));
  };
  std::vector<RingVertex> ring(n), inner;
  for (size_t i = 0; i < n; ++i) ring[i] = {corners[i], hasUV ? uvs[i] : Vec2::Zero(), i};
  // Each ring inward holds every 4th vertex of the one outside it, a band of about two of its edges further in
  // (triangles about twice as high as their outer edge); from 32 vertices, a fan round the centre.
  constexpr size_t kFanAt = 32;
  constexpr double kBand = 2.0;
  const double step = radius > 0 ? perimeter / radius : 0;  // 2π for a circle
  double scale = 1;
  while (ring.size() > kFanAt) {
    const size_t outer = ring.size(), count = (outer + 3) / 4;
    scale *= std::max(0.5, 1 - kBand * step / double(outer));
    inner.clear();
    for (size_t j = 0; j < count; ++j) inner.push_back(added(ring[4 * j].src, scale));
    // Group j: the outer edges from vertex 4j (at most 4), the first half fanned to inner j, the rest to inner j+1.
    for (size_t j = 0; j < count; ++j) {
      const size_t edges = std::min<size_t>(4, outer - 4 * j), half = edges / 2;
      const RingVertex &a = inner[j], &b = inner[(j + 1) % count];
      auto o = [&](size_t t) -> const RingVertex& { return ring[(4 * j + t) % outer]; };
      for (size_t t = 0; t < half; ++t) triangle(o(t), o(t + 1), a);
      triangle(o(half), b, a);
      for (size_t t = half; t < edges; ++t) triangle(o(t), o(t + 1), b);
    }
    ring.swap(inner);
  }
  const RingVertex c = added(0, 0);
  for (size_t t = 0; t < ring.size(); ++t) triangle(ring[t], ring[(t + 1) % ring.size()], c);
  return m.positions.size() - before;
}

}  // namespace

std::vector<LargeFace> triangulateLargeFaces(CleanMesh& clean, size_t maxCorners) {
  std::vector<LargeFace> out;
  PolyMesh& m = clean.mesh;
  const size_t nf = m.faceCount();
  bool any = false;
  for (size_t f = 0; f < nf && !any; ++f) any = m.faceSize(f) > maxCorners;
  if (!any) return out;
  const bool hasUV = !m.cornerUV.empty();
  std::vector<uint32_t> faceVerts, faceStart{0}, faceToFile;
  std::vector<Vec2> cornerUV;
  std::vector<uint32_t> corners;
  std::vector<Vec2> uvs;
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t b = m.faceStart[f], e = m.faceStart[f + 1];
    const uint32_t fileFace = f < clean.cleanFaceToFile.size() ? clean.cleanFaceToFile[f] : uint32_t(f);
    if (e - b <= maxCorners) {
      faceVerts.insert(faceVerts.end(), m.faceVerts.begin() + b, m.faceVerts.begin() + e);
      if (hasUV) cornerUV.insert(cornerUV.end(), m.cornerUV.begin() + b, m.cornerUV.begin() + e);
      faceStart.push_back(uint32_t(faceVerts.size()));
      faceToFile.push_back(fileFace);
      continue;
    }
    corners.assign(m.faceVerts.begin() + b, m.faceVerts.begin() + e);
    uvs.clear();
    if (hasUV) uvs.assign(m.cornerUV.begin() + b, m.cornerUV.begin() + e);
    LargeFace record;
    record.cleanFace = uint32_t(faceStart.size() - 1);
    record.fileFace = fileFace;
    record.corners = corners.size();
    record.addedVertices = fillLargeFace(clean, corners, uvs, faceVerts, cornerUV, faceStart);
    record.triangles = faceStart.size() - 1 - record.cleanFace;
    faceToFile.resize(faceStart.size() - 1, fileFace);
    out.push_back(record);
  }
  m.faceVerts = std::move(faceVerts);
  m.faceStart = std::move(faceStart);
  if (hasUV) m.cornerUV = std::move(cornerUV);
  clean.cleanFaceToFile = std::move(faceToFile);
  return out;
}

void warnLargeFaces(std::vector<Tube>& tubes, const std::vector<LargeFace>& large) {
  if (large.empty()) return;
  for (Tube& tube : tubes) {
    // Both in clean face order: a face's first triangle is in the tube holding it.
    size_t split = 0, k = 0;
    const LargeFace* first = nullptr;
    for (uint32_t f : tube.cleanFace) {
      while (k < large.size() && large[k].cleanFace < f) ++k;
      if (k == large.size()) break;
      if (large[k].cleanFace != f) continue;
      if (split++ == 0) first = &large[k];
    }
    if (split == 0) continue;
    const std::string corners = std::to_string(first->corners) + " corners";
    tube.warnings.push_back(
        split == 1 ? "file face " + std::to_string(first->fileFace) + " (" + corners + ") split into " +
                         std::to_string(first->triangles) + " triangles round " +
                         std::to_string(first->addedVertices) + " added vertices: faces of more than " +
                         std::to_string(kMaxPolygonCorners) + " corners are triangulated first"
                   : std::to_string(split) + " faces of more than " + std::to_string(kMaxPolygonCorners) +
                         " corners split into triangles (first: file face " + std::to_string(first->fileFace) +
                         ", " + corners + ")");
  }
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
