// Repairs before the field (docs/method.md §1): small holes in a tube's wall are filled, so the field sees a simple tube.
//
// The rule (docs/method.md §1): the loop with the longest perimeter is an end (the root candidate). From it, a
// graph (Dijkstra) distance d over the tube's edges stands in for the field. Another loop L is a hole when
//   (a) the surface goes on past it: max d over the tube > max d over L + h, and
//   (b) it is small against the cross-section there: perimeter(L) < 0.5 × the length of the level set of d at
//       min d over L − h (the ring just rootward of L; the component nearest L's centroid),
// h being L's mean edge length. An open end fails (a) (nothing lies past a tube's end, tapered or tilted); an
// open branch fails (b) (the ring rootward of its end goes round the branch alone). A hole is filled with a fan
// from a new vertex at its centroid, appended after the tube's own vertices (it has no clean vertex).
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hairtubes/isolines.h"
#include "hairtubes/repair.h"

namespace hairtubes {

namespace {

constexpr double kHoleFraction = 0.5;  // (b): a hole's perimeter is under half the ring rootward of it

double loopPerimeter(const PolyMesh& m, const std::vector<uint32_t>& loop) {
  double p = 0;
  for (size_t i = 0; i < loop.size(); ++i) p += (m.positions[loop[(i + 1) % loop.size()]] - m.positions[loop[i]]).norm();
  return p;
}

// Shortest edge-path distance from the vertices of `sources`. Ties pop in vertex order: deterministic.
Eigen::VectorXd graphDistance(const PolyMesh& m, const std::vector<uint32_t>& sources) {
  const size_t nv = m.vertexCount();
  // Neighbours in CSR (one allocation, not one per vertex), in the order the faces list them.
  std::vector<uint32_t> start(nv + 1, 0), adj(2 * m.faceVerts.size());
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    for (size_t i = 0; i < n; ++i) ++start[v[i] + 1], ++start[v[i + 1 == n ? 0 : i + 1] + 1];  // no `%`: a divide
  }
  for (size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
  std::vector<uint32_t> at(start.begin(), start.end() - 1);
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t a = v[i], b = v[i + 1 == n ? 0 : i + 1];
      adj[at[a]++] = b;
      adj[at[b]++] = a;
    }
  }
  Eigen::VectorXd d = Eigen::VectorXd::Constant(Eigen::Index(nv), std::numeric_limits<double>::infinity());
  // A binary heap of vertices with their place in it (decrease-key: each vertex in it once, no stale entries),
  // ordered by (distance, vertex). Any order of equal distances gives the same d: a vertex's distance is the least
  // over its neighbours of theirs plus the edge, and one popped no earlier cannot lower it.
  std::vector<uint32_t> heap;
  std::vector<int32_t> place(nv, -1);
  auto before = [&](uint32_t a, uint32_t b) { return d[a] < d[b] || (d[a] == d[b] && a < b); };
  auto up = [&](size_t i) {
    const uint32_t x = heap[i];
    for (; i > 0 && before(x, heap[(i - 1) / 2]); i = (i - 1) / 2) {
      heap[i] = heap[(i - 1) / 2];
      place[heap[i]] = int32_t(i);
    }
    heap[i] = x;
    place[x] = int32_t(i);
  };
  auto down = [&](size_t i) {
    const uint32_t x = heap[i];
    for (size_t c; (c = 2 * i + 1) < heap.size(); i = c) {
      if (c + 1 < heap.size() && before(heap[c + 1], heap[c])) ++c;
      if (!before(heap[c], x)) break;
      heap[i] = heap[c];
      place[heap[i]] = int32_t(i);
    }
    heap[i] = x;
    place[x] = int32_t(i);
  };
  auto lower = [&](uint32_t v, double dist) {
    d[v] = dist;
    if (place[v] < 0) {
      place[v] = int32_t(heap.size());
      heap.push_back(v);
    }
    up(size_t(place[v]));
  };
  for (uint32_t s : sources) lower(s, 0.0);
  while (!heap.empty()) {
    const uint32_t v = heap.front();
    place[v] = -2;  // done
    heap.front() = heap.back();
    heap.pop_back();
    if (!heap.empty()) down(0);
    const double dist = d[v];
    for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
      const uint32_t w = adj[k];
      if (place[w] == -2) continue;
      const double nd = dist + (m.positions[w] - m.positions[v]).norm();
      if (nd < d[w]) lower(w, nd);
    }
  }
  return d;
}

// Length of the level set of d at `value` nearest `centre` (0 when there is none).
double ringLengthNear(const PolyMesh& m, const Eigen::VectorXd& d, double value, const Vec3& centre) {
  double best = std::numeric_limits<double>::infinity(), length = 0;
  for (const Isoline& line : traceIsolines(m, d, value)) {
    double near = std::numeric_limits<double>::infinity();
    for (const Vec3& p : line.points) near = std::min(near, (p - centre).squaredNorm());
    if (near < best) best = near, length = line.length();
  }
  return length;
}

// Whether boundary edge a→b runs along its face (so a fan closing it must run b→a).
bool runsAlongFace(const PolyMesh& m, uint32_t a, uint32_t b) {
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    for (size_t i = 0; i < n; ++i)
      if (v[i] == a && v[(i + 1) % n] == b) return true;
  }
  return false;
}

std::string format(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

}  // namespace

std::vector<std::string> fillSmallHoles(Tube& tube, Topology& topo) {
  std::vector<std::string> warnings;
  const size_t loops = topo.boundaryLoops.size();
  if (loops < 2 || !topo.manifold()) return warnings;
  PolyMesh& m = tube.mesh;
  std::vector<double> perimeter(loops);
  size_t root = 0;
  for (size_t i = 0; i < loops; ++i) {
    perimeter[i] = loopPerimeter(m, topo.boundaryLoops[i]);
    if (perimeter[i] > perimeter[root]) root = i;
  }
  const Eigen::VectorXd d = graphDistance(m, topo.boundaryLoops[root]);
  if (!d.allFinite()) return warnings;  // not connected: a tube always is
  const double far = d.maxCoeff();

  struct Hole { size_t loop; double ring; };
  std::vector<Hole> holes;
  for (size_t i = 0; i < loops; ++i) {
    const std::vector<uint32_t>& loop = topo.boundaryLoops[i];
    if (i == root || loop.size() < 3) continue;
    const double h = perimeter[i] / double(loop.size());
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    Vec3 centre = Vec3::Zero();
    for (uint32_t v : loop) {
      lo = std::min(lo, d[v]);
      hi = std::max(hi, d[v]);
      centre += m.positions[v];
    }
    centre /= double(loop.size());
    if (!(far > hi + h) || !(lo > 0)) continue;  // (a): nothing past it, or it touches the root loop
    const double level = lo > 2 * h ? lo - h : 0.5 * lo;
    const double ring = ringLengthNear(m, d, level, centre);
    if (perimeter[i] < kHoleFraction * ring) holes.push_back({i, ring});
  }
  if (holes.empty()) return warnings;

  for (const Hole& hole : holes) {
    const std::vector<uint32_t>& loop = topo.boundaryLoops[hole.loop];
    const size_t n = loop.size();
    Vec3 centre = Vec3::Zero();
    for (uint32_t v : loop) centre += m.positions[v];
    centre /= double(n);
    const uint32_t c = uint32_t(m.positions.size());
    m.positions.push_back(centre);
    if (!m.vertexColor.empty()) {
      Vec3 colour = Vec3::Zero();
      for (uint32_t v : loop) colour += m.vertexColor[v];
      m.vertexColor.push_back(colour / double(n));
    }
    const bool along = runsAlongFace(m, loop[0], loop[1]);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t a = loop[i], b = loop[(i + 1) % n];
      m.addFace(along ? std::vector<uint32_t>{b, a, c} : std::vector<uint32_t>{a, b, c});
      if (!m.cornerUV.empty()) {
        // No UVs of its own: each corner takes the UV of a corner of the same vertex; the centre their mean.
        Vec2 ua = Vec2::Zero(), ub = Vec2::Zero();
        for (size_t k = 0; k + 3 < m.faceVerts.size(); ++k) {
          if (m.faceVerts[k] == a) ua = m.cornerUV[k];
          if (m.faceVerts[k] == b) ub = m.cornerUV[k];
        }
        const Vec2 uc = 0.5 * (ua + ub);
        if (along) m.cornerUV.insert(m.cornerUV.end(), {ub, ua, uc});
        else m.cornerUV.insert(m.cornerUV.end(), {ua, ub, uc});
      }
    }
    warnings.push_back("filled a hole of " + std::to_string(n) + " edges (perimeter " +
                       format("%.3g", perimeter[hole.loop]) + ", " +
                       format("%.0f", 100 * perimeter[hole.loop] / hole.ring) + " % of the cross-section there)");
  }
  topo = analyzeTopology(m);
  return warnings;
}

}  // namespace hairtubes
