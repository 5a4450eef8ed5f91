// Test helper: the level-set tracer as it was before the bucket index and the reused storage (isolines.cpp,
// 2026-12), step for step, but testing each face's corners instead of face ranges: the reference the optimised
// tracer must match bit for bit. Header-only, in its own namespace.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "hairtubes/isolines.h"

namespace isoref {

using hairtubes::Isoline;
using hairtubes::PolyMesh;
using hairtubes::SurfacePoint;
using hairtubes::Vec3;
using hairtubes::faceCenter;

// A crossing of the level set with an edge or a spoke.
struct Node {
  Vec3 p;
  bool spoke = false;
  uint32_t a = 0, b = 0;  // edge: vertex pair a < b; spoke: face, corner
  double t = 0;           // edge: fraction from a to b; spoke: fraction from the centre to the corner
  int seg[2] = {-1, -1};  // incident segments (a manifold crossing has at most two)
  int rep = -1;           // representative node after merging edge crossings
};

// A piece of the level set inside fan triangle (centre of `face`, corner, corner+1).
struct Seg {
  int node[2];
  uint32_t face, corner;
  bool used = false;
};

// Where node `nd` lies in fan triangle (face, corner), as a SurfacePoint.
inline SurfacePoint locate(const PolyMesh& mesh, const Node& nd, uint32_t face, uint32_t corner) {
  SurfacePoint sp;
  sp.face = face;
  sp.corner = corner;
  if (nd.spoke) {
    // Spoke `nd.b` is the first edge of triangle nd.b and the last edge of triangle nd.b − 1.
    if (nd.b == corner) sp.b1 = nd.t;
    else sp.b2 = nd.t;
  } else {
    const uint32_t* v = mesh.face(face);
    if (v[corner] == nd.a) { sp.b1 = 1 - nd.t; sp.b2 = nd.t; }
    else { sp.b1 = nd.t; sp.b2 = 1 - nd.t; }
  }
  return sp;
}

inline std::vector<Isoline> traceIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value) {
  std::vector<Isoline> out;
  const size_t F = mesh.faceCount();
  if (size_t(field.size()) != mesh.vertexCount() || !std::isfinite(value)) return out;

  std::vector<Node> nodes;
  std::vector<Seg> segs;
  std::vector<int> spokeNode;  // per corner of the current face
  for (size_t f = 0; f < F; ++f) {
    const uint32_t* v = mesh.face(f);
    const uint32_t n = uint32_t(mesh.faceSize(f));
    // Straddled iff some corner is below the value and some is at or above it.
    bool below = false, above = false;
    for (uint32_t i = 0; i < n; ++i) (field[v[i]] < value ? below : above) = true;
    if (!(below && above)) continue;

    const Vec3 c = faceCenter(mesh, f);
    double fc = 0;
    for (uint32_t i = 0; i < n; ++i) fc += field[v[i]];
    fc /= double(n);
    const bool aboveC = fc >= value;

    spokeNode.assign(n, -1);
    for (uint32_t i = 0; i < n; ++i) {
      const double fi = field[v[i]];
      if ((fi >= value) == aboveC) continue;
      Node nd;
      nd.spoke = true;
      nd.a = uint32_t(f);
      nd.b = i;
      nd.t = (value - fc) / (fi - fc);
      nd.p = (1 - nd.t) * c + nd.t * mesh.positions[v[i]];
      spokeNode[i] = int(nodes.size());
      nodes.push_back(nd);
    }
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t j = (i + 1) % n;
      const bool ai = field[v[i]] >= value, aj = field[v[j]] >= value;
      if (ai == aj && ai == aboveC) continue;
      int ends[2], k = 0;
      if (spokeNode[i] >= 0) ends[k++] = spokeNode[i];
      if (spokeNode[j] >= 0) ends[k++] = spokeNode[j];
      if (ai != aj) {
        // Canonical direction (lower vertex index first) so both faces compute bit-identical points.
        Node nd;
        nd.a = std::min(v[i], v[j]);
        nd.b = std::max(v[i], v[j]);
        const double fa = field[nd.a], fb = field[nd.b];
        nd.t = (value - fa) / (fb - fa);
        nd.p = (1 - nd.t) * mesh.positions[nd.a] + nd.t * mesh.positions[nd.b];
        ends[k++] = int(nodes.size());
        nodes.push_back(nd);
      }
      if (k != 2) continue;  // cannot happen: a straddled triangle crosses exactly two of its edges
      segs.push_back(Seg{{ends[0], ends[1]}, uint32_t(f), i});
    }
  }
  if (segs.empty()) return out;

  // Merge the crossings of a shared edge (one per incident face) into one node.
  std::vector<int> edgeNodes;
  for (size_t i = 0; i < nodes.size(); ++i) {
    nodes[i].rep = int(i);
    if (!nodes[i].spoke) edgeNodes.push_back(int(i));
  }
  std::sort(edgeNodes.begin(), edgeNodes.end(), [&](int x, int y) {
    if (nodes[x].a != nodes[y].a) return nodes[x].a < nodes[y].a;
    if (nodes[x].b != nodes[y].b) return nodes[x].b < nodes[y].b;
    return x < y;
  });
  for (size_t i = 1; i < edgeNodes.size(); ++i) {
    const Node& p = nodes[edgeNodes[i - 1]];
    Node& q = nodes[edgeNodes[i]];
    if (p.a == q.a && p.b == q.b) q.rep = p.rep;
  }
  for (size_t s = 0; s < segs.size(); ++s) {
    for (int e = 0; e < 2; ++e) {
      segs[s].node[e] = nodes[segs[s].node[e]].rep;
      Node& nd = nodes[segs[s].node[e]];
      // A third face on a non-manifold edge is left dangling: its piece becomes an open curve.
      if (nd.seg[0] < 0) nd.seg[0] = int(s);
      else if (nd.seg[1] < 0) nd.seg[1] = int(s);
    }
  }
  auto otherSeg = [&](int node, int s) {
    const Node& nd = nodes[node];
    if (nd.seg[0] == s) return nd.seg[1];
    if (nd.seg[1] == s) return nd.seg[0];
    return -1;
  };
  auto otherNode = [&](int s, int node) { return segs[s].node[0] == node ? segs[s].node[1] : segs[s].node[0]; };

  // Walk each component, starting from its lowest segment (segments are generated in face order).
  for (size_t s0 = 0; s0 < segs.size(); ++s0) {
    if (segs[s0].used) continue;
    // Find out whether the component is open: walk back from node[0] until a dead end or s0 again.
    int startNode = segs[s0].node[0], startSeg = int(s0);
    bool closed = false;
    {
      int node = segs[s0].node[0], s = int(s0);
      for (size_t guard = 0; guard <= segs.size(); ++guard) {
        const int t = otherSeg(node, s);
        if (t < 0 || segs[t].used) { startNode = node; startSeg = s; break; }
        if (t == int(s0)) { closed = true; break; }
        s = t;
        node = otherNode(s, node);
      }
    }
    Isoline iso;
    iso.value = value;
    iso.closed = closed;
    int node = startNode, s = startSeg;
    for (size_t guard = 0; guard <= segs.size(); ++guard) {
      segs[s].used = true;
      iso.points.push_back(nodes[node].p);
      iso.where.push_back(locate(mesh, nodes[node], segs[s].face, segs[s].corner));
      const int next = otherNode(s, node);
      const int t = otherSeg(next, s);
      if (closed && t == startSeg) break;
      if (t < 0 || segs[t].used) {
        // End of an open curve: its last point lives in the triangle of the segment arriving there.
        iso.points.push_back(nodes[next].p);
        iso.where.push_back(locate(mesh, nodes[next], segs[s].face, segs[s].corner));
        if (closed) iso.closed = false;  // only on broken (non-manifold) input
        break;
      }
      node = next;
      s = t;
    }

    // Remove repeated points (a level set through a vertex meets it on several edges and spokes). Keep the
    // last of a run: its triangle is the one of the segment leaving the run, so where[i] stays the triangle
    // of segment i → i+1.
    std::vector<Vec3> pts;
    std::vector<SurfacePoint> wh;
    const size_t m = iso.points.size();
    for (size_t i = 0; i < m; ++i) {
      const bool last = i + 1 == m;
      if (!last && iso.points[i] == iso.points[i + 1]) continue;
      if (last && iso.closed && m > 1 && !pts.empty() && iso.points[i] == pts.front()) continue;
      pts.push_back(iso.points[i]);
      wh.push_back(iso.where[i]);
    }
    if (pts.empty()) {  // everything coincided: a single point
      pts.push_back(iso.points.back());
      wh.push_back(iso.where.back());
    }
    iso.points = std::move(pts);
    iso.where = std::move(wh);
    out.push_back(std::move(iso));
  }
  return out;
}

}  // namespace isoref
