// Non-manifold tubes split into manifold pieces (docs/method.md §1, "Non-manifold pieces"). The rule:
//   1. drop a face with the same corners as an earlier one (up to rotation and reversal): a double-sided card
//      welded to its reversed copy becomes one sheet;
//   2. at an edge of more than two faces, join the faces that traverse it in opposite directions and continue
//      each other most flatly (the directions from the edge into the two faces closest to opposite), greedily,
//      best pair first, ties by face index; every other face is cut loose there. Two cards crossing along an
//      edge stay two whole cards (not four halves); a fan of faces on one edge falls apart into its faces;
//   3. give each vertex one copy per fan: corners joined through the edges kept in 2 (every edge of two faces,
//      and the pairs of 2); the pieces are the connected components over the copies.
// A face still on an edge of more than two faces after 3 (only when faces fold back onto each other around a
// vertex) is detached on its own, so every piece is manifold. Everything is sorted or in face order: deterministic.
#include "hairtubes/manifold_split.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

namespace hairtubes {

namespace {

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// One face's use of an edge: `from` → `to` in the face, at corners cFrom and cTo (indices into faceVerts).
struct HalfEdge {
  uint32_t lo, hi, from, face, cFrom, cTo;
};

// Cleaning leaves no repeated corner in a face, so a face read from its smallest vertex toward its smaller
// neighbour is one sequence for every rotation and reversal.
std::vector<uint32_t> canonicalCorners(const PolyMesh& m, size_t f) {
  const uint32_t* v = m.face(f);
  const size_t n = m.faceSize(f);
  const size_t s = size_t(std::min_element(v, v + n) - v);
  const bool forward = v[(s + 1) % n] < v[(s + n - 1) % n];
  std::vector<uint32_t> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = v[forward ? (s + i) % n : (s + n - i) % n];
  return out;
}

// Faces with the same corners as an earlier face (the first is kept).
std::vector<uint8_t> duplicateFaces(const PolyMesh& m) {
  std::vector<std::pair<std::vector<uint32_t>, uint32_t>> keys;
  keys.reserve(m.faceCount());
  for (size_t f = 0; f < m.faceCount(); ++f) keys.emplace_back(canonicalCorners(m, f), uint32_t(f));
  std::sort(keys.begin(), keys.end());
  std::vector<uint8_t> dup(m.faceCount(), 0);
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) dup[keys[i].second] = 1;
  return dup;
}

std::vector<HalfEdge> sortedHalfEdges(const PolyMesh& m, const std::vector<uint8_t>& dropped) {
  std::vector<HalfEdge> h;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    if (dropped[f]) continue;
    const uint32_t s = m.faceStart[f];
    const uint32_t n = uint32_t(m.faceSize(f));
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t ca = s + i, cb = s + (i + 1) % n, a = m.faceVerts[ca], b = m.faceVerts[cb];
      h.push_back({std::min(a, b), std::max(a, b), a, uint32_t(f), ca, cb});
    }
  }
  std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.face, x.cFrom) < std::tie(y.lo, y.hi, y.face, y.cFrom);
  });
  return h;
}

// Pairs of half-edges [i, j) of one edge of more than two faces, joined by the rule (2.).
void pairAtEdge(const PolyMesh& m, const std::vector<HalfEdge>& h, size_t i, size_t j,
                std::vector<std::pair<uint32_t, uint32_t>>& joins) {
  const Vec3 a = m.positions[h[i].lo], d = m.positions[h[i].hi] - a;
  const double dd = d.dot(d);
  // Unit direction from the edge into each face (its centre's part perpendicular to the edge).
  std::vector<Vec3> into;
  for (size_t k = i; k < j; ++k) {
    const Vec3 w = faceCenter(m, h[k].face) - a;
    const Vec3 u = dd > 0 ? Vec3(w - (w.dot(d) / dd) * d) : w;
    const double len = u.norm();
    into.push_back(len > 0 ? Vec3(u / len) : Vec3::Zero());
  }
  // (cosine of the angle between the two directions: −1 is flat; then the faces, then the half-edges).
  std::vector<std::tuple<double, uint32_t, uint32_t, uint32_t, uint32_t>> candidates;
  for (size_t x = i; x < j; ++x)
    for (size_t y = x + 1; y < j; ++y)
      if (h[x].from != h[y].from && h[x].face != h[y].face)
        candidates.emplace_back(into[x - i].dot(into[y - i]), std::min(h[x].face, h[y].face),
                                std::max(h[x].face, h[y].face), uint32_t(x), uint32_t(y));
  std::sort(candidates.begin(), candidates.end());
  std::vector<uint8_t> taken(j - i, 0);
  for (const auto& c : candidates) {
    const uint32_t x = std::get<3>(c), y = std::get<4>(c);
    if (taken[x - i] || taken[y - i]) continue;
    taken[x - i] = taken[y - i] = 1;
    joins.emplace_back(x, y);
  }
}

std::string idList(int first, const std::vector<int>& extra) {
  std::string s = std::to_string(first);
  if (extra.size() > 2) return s + ", " + std::to_string(extra.front()) + "–" + std::to_string(extra.back());
  for (int id : extra) s += ", " + std::to_string(id);
  return s;
}

std::string plural(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The split of a tube known to be non-manifold (and finite).
ManifoldSplit splitPieces(const Tube& tube) {
  ManifoldSplit out;
  const PolyMesh& m = tube.mesh;
  std::vector<uint8_t> dropped = duplicateFaces(m);
  out.duplicateFaces = size_t(std::count(dropped.begin(), dropped.end(), uint8_t(1)));

  // 2. The joins across edges: every edge of two faces, the chosen pairs of edges of more.
  const std::vector<HalfEdge> h = sortedHalfEdges(m, dropped);
  std::vector<std::pair<uint32_t, uint32_t>> joins;
  for (size_t i = 0; i < h.size();) {
    size_t j = i + 1;
    while (j < h.size() && h[j].lo == h[i].lo && h[j].hi == h[i].hi) ++j;
    if (j - i == 2) joins.emplace_back(uint32_t(i), uint32_t(i + 1));
    if (j - i > 2) {
      ++out.cutEdges;
      pairAtEdge(m, h, i, j, joins);
    }
    i = j;
  }

  // 3. Vertex copies: classes of corners joined across kept edges. Faces left on an edge of more than two
  // faces are detached and the classes redone (each round detaches at least one face, so this ends).
  const size_t corners = m.faceVerts.size();
  std::vector<uint8_t> detached(m.faceCount(), 0);
  std::vector<int32_t> copy(corners, -1);
  size_t copies = 0;
  while (true) {
    UnionFind uf(corners);
    for (const auto& [x, y] : joins) {
      if (detached[h[x].face] || detached[h[y].face]) continue;
      // Corners at the same vertex: a join across a→b pairs the two corners at a and the two at b.
      const bool same = h[x].from == h[y].from;
      uf.join(h[x].cFrom, same ? h[y].cFrom : h[y].cTo);
      uf.join(h[x].cTo, same ? h[y].cTo : h[y].cFrom);
    }
    std::fill(copy.begin(), copy.end(), -1);
    copies = 0;
    std::vector<int32_t> rootCopy(corners, -1);
    for (size_t f = 0; f < m.faceCount(); ++f) {
      if (dropped[f]) continue;
      for (uint32_t c = m.faceStart[f]; c < m.faceStart[f + 1]; ++c) {
        const uint32_t r = uf.find(c);
        if (rootCopy[r] < 0) rootCopy[r] = int32_t(copies++);
        copy[c] = rootCopy[r];
      }
    }
    std::vector<std::tuple<int32_t, int32_t, uint32_t>> edges;  // (copy lo, copy hi, face)
    for (const HalfEdge& e : h) {
      const int32_t a = copy[e.cFrom], b = copy[e.cTo];
      edges.emplace_back(std::min(a, b), std::max(a, b), e.face);
    }
    std::sort(edges.begin(), edges.end());
    bool again = false;
    for (size_t i = 0; i < edges.size();) {
      size_t j = i + 1;
      while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[i]) &&
             std::get<1>(edges[j]) == std::get<1>(edges[i]))
        ++j;
      if (j - i > 2) {
        for (size_t k = i; k < j; ++k) detached[std::get<2>(edges[k])] = 1;
        again = true;
      }
      i = j;
    }
    if (!again) break;
  }
  {
    std::vector<int32_t> firstCopy(m.vertexCount(), -1);
    std::vector<uint8_t> split(m.vertexCount(), 0);
    for (size_t c = 0; c < corners; ++c) {
      if (copy[c] < 0) continue;
      const uint32_t v = m.faceVerts[c];
      if (firstCopy[v] < 0) firstCopy[v] = copy[c];
      else if (firstCopy[v] != copy[c]) split[v] = 1;
    }
    out.splitVertices = size_t(std::count(split.begin(), split.end(), uint8_t(1)));
  }

  // Pieces: components of faces over the copies, in order of their first face; local vertices in order of
  // first appearance (as splitTubes numbers tubes).
  UnionFind pieceOf(copies);
  for (size_t f = 0; f < m.faceCount(); ++f) {
    if (dropped[f]) continue;
    for (uint32_t c = m.faceStart[f] + 1; c < m.faceStart[f + 1]; ++c)
      pieceOf.join(uint32_t(copy[m.faceStart[f]]), uint32_t(copy[c]));
  }
  std::vector<int32_t> rootPiece(copies, -1), local(copies, -1);
  const bool hasUV = !m.cornerUV.empty(), hasColor = !m.vertexColor.empty();
  for (size_t f = 0; f < m.faceCount(); ++f) {
    if (dropped[f]) continue;
    const uint32_t root = pieceOf.find(uint32_t(copy[m.faceStart[f]]));
    if (rootPiece[root] < 0) {
      rootPiece[root] = int32_t(out.pieces.size());
      out.pieces.emplace_back();
      out.pieces.back().id = out.pieces.size() == 1 ? tube.id : -1;
    }
    Tube& t = out.pieces[size_t(rootPiece[root])];
    for (uint32_t c = m.faceStart[f]; c < m.faceStart[f + 1]; ++c) {
      const int32_t k = copy[c];
      const uint32_t v = m.faceVerts[c];
      if (local[k] < 0) {
        local[k] = int32_t(t.cleanVertex.size());
        t.cleanVertex.push_back(tube.cleanVertex[v]);
        t.mesh.positions.push_back(m.positions[v]);
        if (hasColor) t.mesh.vertexColor.push_back(m.vertexColor[v]);
      }
      t.mesh.faceVerts.push_back(uint32_t(local[k]));
      if (hasUV) t.mesh.cornerUV.push_back(m.cornerUV[c]);
    }
    t.mesh.faceStart.push_back(uint32_t(t.mesh.faceVerts.size()));
    t.cleanFace.push_back(tube.cleanFace[f]);
  }
  for (Tube& t : out.pieces) t.warnings = tube.warnings;
  return out;
}

}  // namespace

ManifoldSplit splitNonManifold(const Tube& tube) {
  if (!tube.hasNonFinite && !analyzeTopology(tube.mesh).manifold()) return splitPieces(tube);
  ManifoldSplit out;
  out.pieces.push_back(tube);
  return out;
}

std::vector<Tube> splitNonManifoldTubes(std::vector<Tube> tubes, std::vector<Topology>* topology) {
  std::vector<Topology> own;
  if (!topology) {
    for (const Tube& t : tubes) own.push_back(analyzeTopology(t.mesh));
    topology = &own;
  }
  std::vector<Topology>& topo = *topology;
  const size_t original = tubes.size();
  std::vector<Tube> extra;
  for (size_t i = 0; i < original; ++i) {
    if (tubes[i].hasNonFinite || topo[i].manifold()) continue;
    ManifoldSplit s = splitPieces(tubes[i]);
    std::vector<int> ids;
    for (size_t k = 1; k < s.pieces.size(); ++k) ids.push_back(int(original + extra.size() + k - 1));
    std::vector<std::string> what;
    if (s.duplicateFaces > 0) what.push_back("dropped " + plural(s.duplicateFaces, "duplicate face", "duplicate faces"));
    if (s.cutEdges > 0) what.push_back("cut " + plural(s.cutEdges, "edge", "edges") + " shared by more than two faces");
    if (s.splitVertices > 0) what.push_back("split " + plural(s.splitVertices, "vertex", "vertices"));
    std::string warning = "non-manifold tube " + std::to_string(tubes[i].id) + " became " +
                          plural(s.pieces.size(), "manifold piece", "manifold pieces") + " (" +
                          (s.pieces.size() == 1 ? "tube " : "tubes ") + idList(tubes[i].id, ids) + "):";
    for (size_t k = 0; k < what.size(); ++k) warning += (k ? ", " : " ") + what[k];
    for (size_t k = 0; k < s.pieces.size(); ++k) {
      s.pieces[k].warnings.push_back(warning);
      if (k > 0) s.pieces[k].id = ids[k - 1];
    }
    tubes[i] = std::move(s.pieces[0]);
    topo[i] = analyzeTopology(tubes[i].mesh);
    for (size_t k = 1; k < s.pieces.size(); ++k) extra.push_back(std::move(s.pieces[k]));
  }
  for (Tube& t : extra) {
    topo.push_back(analyzeTopology(t.mesh));
    tubes.push_back(std::move(t));
  }
  return tubes;
}

}  // namespace hairtubes
