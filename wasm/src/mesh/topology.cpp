// Half-edge facts of a polygon mesh: edges, boundary loops (docs/method.md §5), non-manifold edges and vertices,
// orientation consistency, Euler characteristic and genus (§1's validation report), face adjacency.
// Edges are found by sorting half-edges on their (min, max) vertex pair, so every result is deterministic.
#include <algorithm>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

namespace {

// One face's use of an edge: `from` in the face at corner cFrom, the other end at corner cTo (faceVerts indices).
struct HalfEdge {
  uint32_t lo, hi;      // the undirected edge
  uint32_t from;        // direction in its face: from → to(), where to() is the other end
  uint32_t face;
  uint32_t cFrom, cTo;  // the corners at from and at to()
  uint32_t to() const { return from == lo ? hi : lo; }
  // cFrom breaks ties only where a face runs one edge the same way twice (identical otherwise).
  bool operator<(const HalfEdge& o) const {
    return std::tie(lo, hi, face, from, cFrom) < std::tie(o.lo, o.hi, o.face, o.from, o.cFrom);
  }
};

// Sorting a small run of elements by `less` (insertion sort: runs here are a vertex's few edges).
template <class T, class Less>
void sortRun(T* b, T* e, Less less) {
  if (e - b < 2) return;  // an empty run may be a null pointer: null + 1 is undefined (found by fuzz_pipeline)
  for (T* i = b + 1; i < e; ++i) {
    T x = *i;
    T* j = i;
    for (; j > b && less(x, *(j - 1)); --j) *j = *(j - 1);
    *j = x;
  }
}

// Items bucketed by key(item) < buckets (a counting sort, stable), then each bucket sorted by `less`: the order
// of one std::sort by `less` when key is its leading field, in linear time (a vertex has few edges).
template <class T, class Key, class Less>
void bucketSort(std::vector<T>& items, size_t buckets, Key key, Less less) {
  std::vector<uint32_t> start(buckets + 1, 0);
  for (const T& x : items) ++start[key(x) + 1];
  for (size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  std::vector<T> out(items.size());
  std::vector<uint32_t> at(start.begin(), start.end() - 1);
  for (const T& x : items) out[at[key(x)]++] = x;
  for (size_t b = 0; b < buckets; ++b) {
    if (start[b + 1] - start[b] > 32) std::sort(out.data() + start[b], out.data() + start[b + 1], less);
    else sortRun(out.data() + start[b], out.data() + start[b + 1], less);
  }
  items.swap(out);
}

std::vector<HalfEdge> sortedHalfEdges(const PolyMesh& m) {
  std::vector<HalfEdge> h;
  h.reserve(m.faceVerts.size());
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    const uint32_t s = m.faceStart[f];
    for (size_t i = 0; i < n; ++i) {
      const size_t j = i + 1 < n ? i + 1 : 0;
      const uint32_t a = v[i], b = v[j];
      h.push_back({std::min(a, b), std::max(a, b), a, uint32_t(f), uint32_t(s + i), uint32_t(s + j)});
    }
  }
  bucketSort(h, m.vertexCount(), [](const HalfEdge& e) { return e.lo; },
             [](const HalfEdge& a, const HalfEdge& b) { return a < b; });
  return h;
}

// Runs of half-edges with the same undirected edge: [begin, end) index pairs.
template <class Fn>
void forEachEdge(const std::vector<HalfEdge>& h, Fn fn) {
  for (size_t i = 0; i < h.size();) {
    size_t j = i + 1;
    while (j < h.size() && h[j].lo == h[i].lo && h[j].hi == h[i].hi) ++j;
    fn(i, j);
    i = j;
  }
}

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Vertices whose incident faces split into more than one fan (faces joined across edges at the vertex):
// a pinch, e.g. two boundary cycles through one vertex. Union-find over corners of the same vertex: the corners
// at an edge's end, over the half-edges of that edge (the sorted runs of `h`: no second sort of spokes).
size_t countNonManifoldVertices(const PolyMesh& m, const std::vector<HalfEdge>& h) {
  std::vector<uint32_t> parent(m.faceVerts.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto join = [&](uint32_t a, uint32_t b) {
    a = findRoot(parent, a), b = findRoot(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  forEachEdge(h, [&](size_t i, size_t j) {
    const HalfEdge& e = h[i];
    const uint32_t atLo = e.from == e.lo ? e.cFrom : e.cTo, atHi = e.from == e.lo ? e.cTo : e.cFrom;
    if (e.lo == e.hi) join(atLo, atHi);  // an edge from a vertex to itself: both corners are at it
    for (size_t k = i + 1; k < j; ++k) {
      const HalfEdge& g = h[k];
      join(atLo, g.from == g.lo ? g.cFrom : g.cTo);
      join(atHi, g.from == g.lo ? g.cTo : g.cFrom);
    }
  });
  std::vector<uint32_t> fans(m.vertexCount(), 0);
  size_t pinched = 0;
  for (uint32_t c = 0; c < parent.size(); ++c)
    if (findRoot(parent, c) == c && ++fans[m.faceVerts[c]] == 2) ++pinched;
  return pinched;
}

// Boundary half-edges chained into cycles. Each walk starts at the lowest vertex with an unused boundary
// edge and follows the faces' direction (an edge against it only where orientation is inconsistent);
// revisiting a vertex of the current path cuts that cycle out, so pinched boundaries give simple loops.
std::vector<std::vector<uint32_t>> boundaryLoops(const std::vector<HalfEdge>& h, size_t nv) {
  struct BEdge { uint32_t from, to; };
  std::vector<BEdge> edges;
  forEachEdge(h, [&](size_t i, size_t j) {
    if (j - i == 1 && h[i].lo != h[i].hi) edges.push_back({h[i].from, h[i].to()});
  });
  std::vector<std::vector<uint32_t>> loops;
  if (edges.empty()) return loops;
  // Incidence lists per vertex (CSR by a counting pass), outgoing first, each by the other endpoint, then edge.
  struct Inc { uint32_t incoming, other, edge; };
  std::vector<uint32_t> start(nv + 1, 0);
  for (const BEdge& e : edges) ++start[e.from + 1], ++start[e.to + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<Inc> inc(2 * edges.size());
  {
    std::vector<uint32_t> at(start.begin(), start.end() - 1);
    for (uint32_t e = 0; e < edges.size(); ++e) {
      inc[at[edges[e].from]++] = {0, edges[e].to, e};
      inc[at[edges[e].to]++] = {1, edges[e].from, e};
    }
  }
  auto less = [](const Inc& x, const Inc& y) {
    return std::tie(x.incoming, x.other, x.edge) < std::tie(y.incoming, y.other, y.edge);
  };
  std::vector<uint32_t> boundaryVertices;  // ascending: the walks' starts
  for (uint32_t v = 0; v < nv; ++v) {
    if (start[v + 1] == start[v]) continue;
    boundaryVertices.push_back(v);
    if (start[v + 1] - start[v] > 32) std::sort(inc.data() + start[v], inc.data() + start[v + 1], less);
    else sortRun(inc.data() + start[v], inc.data() + start[v + 1], less);
  }

  std::vector<uint8_t> used(edges.size(), 0);
  std::vector<int32_t> onPath(nv, -1);
  auto nextEdge = [&](uint32_t v, uint32_t& other) {
    for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
      const uint32_t e = inc[k].edge;
      if (!used[e]) {
        used[e] = 1;
        other = inc[k].other;
        return true;
      }
    }
    return false;
  };
  auto emit = [&](std::vector<uint32_t> loop, bool closed) {
    if (closed) std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    loops.push_back(std::move(loop));
  };
  std::vector<uint32_t> path;
  for (uint32_t v : boundaryVertices) {
    uint32_t next = 0;
    while (nextEdge(v, next)) {
      path.assign(1, v);
      onPath[v] = 0;
      while (true) {
        if (onPath[next] >= 0) {  // closed a cycle: cut it out
          const size_t at = size_t(onPath[next]);
          emit(std::vector<uint32_t>(path.begin() + long(at), path.end()), true);
          for (size_t k = at + 1; k < path.size(); ++k) onPath[path[k]] = -1;
          path.resize(at + 1);
          if (path.size() == 1) break;
        } else {
          onPath[next] = int32_t(path.size());
          path.push_back(next);
        }
        if (!nextEdge(path.back(), next)) {  // dead end: only next to non-manifold edges
          emit(path, false);
          break;
        }
      }
      for (uint32_t p : path) onPath[p] = -1;
    }
  }
  std::sort(loops.begin(), loops.end());
  return loops;
}

}  // namespace

// Whether every face can get a flip bit such that across each two-face edge the two faces, flipped, run the
// edge in opposite directions: union-find carrying each face's flip relative to its root (parity), a
// contradiction on any edge is a loop of faces whose windings cannot agree (a Möbius strip's band).
class FlipParity {
 public:
  explicit FlipParity(size_t faces) : parent_(faces), parity_(faces, 0) {
    for (size_t f = 0; f < faces; ++f) parent_[f] = uint32_t(f);
  }
  // Records "a and b differ in flip by `differ`"; false when that contradicts what is known.
  bool join(uint32_t a, uint32_t b, uint8_t differ) {
    const auto [ra, pa] = find(a);
    const auto [rb, pb] = find(b);
    if (ra == rb) return (pa ^ pb) == differ;
    parent_[ra] = rb;
    parity_[ra] = uint8_t(pa ^ pb ^ differ);
    return true;
  }

 private:
  std::pair<uint32_t, uint8_t> find(uint32_t x) {
    uint8_t p = 0;
    uint32_t r = x;
    while (parent_[r] != r) p ^= parity_[r], r = parent_[r];
    // Path compression, keeping each node's parity relative to the root.
    uint8_t q = p;
    while (parent_[x] != r) {
      const uint32_t next = parent_[x];
      const uint8_t own = parity_[x];
      parent_[x] = r;
      parity_[x] = q;
      q ^= own;
      x = next;
    }
    return {r, p};
  }
  std::vector<uint32_t> parent_;
  std::vector<uint8_t> parity_;
};

Topology analyzeTopology(const PolyMesh& mesh) {
  Topology t;
  const std::vector<HalfEdge> h = sortedHalfEdges(mesh);
  FlipParity flips(mesh.faceCount());
  forEachEdge(h, [&](size_t i, size_t j) {
    ++t.edges;
    if (j - i > 2) ++t.nonManifoldEdges;
    if (j - i == 2 && h[i].from == h[i + 1].from) ++t.inconsistentOrientation;
    // Same direction: exactly one of the two faces must flip; opposite: both or neither.
    if (j - i == 2 && h[i].face != h[i + 1].face &&
        !flips.join(h[i].face, h[i + 1].face, h[i].from == h[i + 1].from ? 1 : 0))
      t.orientable = false;
  });
  t.nonManifoldVertices = countNonManifoldVertices(mesh, h);
  t.boundaryLoops = boundaryLoops(h, mesh.vertexCount());
  t.euler = int(mesh.vertexCount()) - int(t.edges) + int(mesh.faceCount());
  const int twiceGenus = 2 - t.euler - int(t.boundaryLoops.size());
  // Odd or negative: not a single orientable surface (e.g. a Möbius strip, or several components).
  t.genus = t.manifold() && twiceGenus >= 0 && twiceGenus % 2 == 0 ? twiceGenus / 2 : -1;
  return t;
}

FaceAdjacency faceAdjacency(const PolyMesh& mesh) {
  const std::vector<HalfEdge> h = sortedHalfEdges(mesh);
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  forEachEdge(h, [&](size_t i, size_t j) {
    for (size_t a = i; a < j; ++a)
      for (size_t b = i; b < j; ++b)
        if (h[a].face != h[b].face) pairs.emplace_back(h[a].face, h[b].face);
  });
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  FaceAdjacency adj;
  adj.start.assign(mesh.faceCount() + 1, 0);
  for (const auto& p : pairs) ++adj.start[p.first + 1];
  for (size_t f = 0; f < mesh.faceCount(); ++f) adj.start[f + 1] += adj.start[f];
  adj.neighbours.reserve(pairs.size());
  for (const auto& p : pairs) adj.neighbours.push_back(p.second);
  return adj;
}

}  // namespace hairtubes
