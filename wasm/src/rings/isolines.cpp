// Level sets of a per-vertex field on a polygon mesh (docs/method.md §4).
//
// Each polygon is split into a fan around its vertex average carrying the averaged value, so the field is
// linear on every fan triangle and n-gons and saddles behave like triangles. A vertex value ≥ iso counts as
// above (symbolic perturbation): a crossing is never "at" a vertex, only inside an edge or a spoke (its
// position may coincide with the vertex; such repeats are removed after chaining).
//
// Chaining: a crossing on a polygon edge is identified by its undirected vertex pair, so the segments of the
// two faces sharing the edge meet there; a crossing on a spoke is private to its face. Only faces whose
// corners straddle the value are visited beyond a sign test, so one call costs O(F) comparisons plus
// O(k) for the k crossings; with indexFaceRanges the comparisons are those of one bucket of faces.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hairtubes/isolines.h"

namespace hairtubes {

Vec3 surfacePosition(const PolyMesh& mesh, const SurfacePoint& p) {
  if (p.face >= mesh.faceCount() || p.corner >= mesh.faceSize(p.face))
    return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  const uint32_t* v = mesh.face(p.face);
  const size_t n = mesh.faceSize(p.face);
  const Vec3 c = faceCenter(mesh, p.face);
  return (1 - p.b1 - p.b2) * c + p.b1 * mesh.positions[v[p.corner]] +
         p.b2 * mesh.positions[v[(p.corner + 1) % n]];
}

std::vector<double> cornerWeights(const PolyMesh& mesh, const SurfacePoint& p) {
  if (p.face >= mesh.faceCount() || p.corner >= mesh.faceSize(p.face)) return {};
  const size_t n = mesh.faceSize(p.face);
  // The centre is the corner average, so its weight is spread evenly over the corners.
  std::vector<double> w(n, (1 - p.b1 - p.b2) / double(n));
  w[p.corner] += p.b1;
  w[(p.corner + 1) % n] += p.b2;
  return w;
}

double Isoline::length() const {
  double len = 0;
  for (size_t i = 0; i + 1 < points.size(); ++i) len += (points[i + 1] - points[i]).norm();
  if (closed && points.size() > 1) len += (points.front() - points.back()).norm();
  return len;
}

namespace {

// A crossing of the level set with an edge or a spoke.
struct Node {
  Vec3 p;
  bool spoke = false;
  uint32_t a = 0, b = 0;  // edge: vertex pair a < b; spoke: face, corner
  double t = 0;           // edge: fraction from a to b; spoke: fraction from the centre to the corner
  int seg[2] = {-1, -1};  // incident segments (a manifold crossing has at most two)
};

// A piece of the level set inside fan triangle (centre of `face`, corner, corner+1).
struct Seg {
  int node[2];
  uint32_t face, corner;
  bool used = false;
};

// Where node `nd` lies in fan triangle (face, corner), as a SurfacePoint.
SurfacePoint locate(const PolyMesh& mesh, const Node& nd, uint32_t face, uint32_t corner) {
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

// Working storage of one trace, kept between calls: a rings stage traces ~100 values per tube, and a fresh
// set of vectors each time cost more than the crossings themselves. Only capacity survives a call.
// Edge (vertex pair a < b) → its crossing's node: the first face to cross an edge makes the node, the other
// face(s) find it. Open addressing; emptied slot by slot after each trace.
class EdgeNodes {
 public:
  int find(uint32_t a, uint32_t b) const {
    if (val_.empty()) return -1;
    const uint64_t key = (uint64_t(a) << 32) | b;
    for (size_t i = slot(key);; i = (i + 1) & (val_.size() - 1)) {
      if (val_[i] < 0) return -1;
      if (key_[i] == key) return val_[i];
    }
  }
  void add(uint32_t a, uint32_t b, int node) {
    if (2 * (used_.size() + 1) > val_.size()) grow();
    put((uint64_t(a) << 32) | b, node);
  }
  void clear() {
    for (uint32_t i : used_) val_[i] = -1;
    used_.clear();
  }

 private:
  size_t slot(uint64_t key) const { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift_); }
  void put(uint64_t key, int node) {
    size_t i = slot(key);
    while (val_[i] >= 0) i = (i + 1) & (val_.size() - 1);
    key_[i] = key;
    val_[i] = node;
    used_.push_back(uint32_t(i));
  }
  void grow() {
    std::vector<std::pair<uint64_t, int>> old;
    for (uint32_t i : used_) old.emplace_back(key_[i], val_[i]);
    const size_t size = std::max<size_t>(256, 2 * val_.size());
    key_.assign(size, 0);
    val_.assign(size, -1);
    shift_ = 64;
    for (size_t s = size; s > 1; s >>= 1) --shift_;
    used_.clear();
    for (const auto& kv : old) put(kv.first, kv.second);
  }
  std::vector<uint64_t> key_;
  std::vector<int> val_;
  std::vector<uint32_t> used_;
  int shift_ = 64;
};

struct Scratch {
  std::vector<Node> nodes;
  std::vector<Seg> segs;
  std::vector<int> spokeNode;
  EdgeNodes edgeNodes;
  std::vector<Vec3> points;
  std::vector<SurfacePoint> where;
};

// The scratch of this thread, given back whole after a trace of a huge level set (more than 2^16 crossings,
// a few MB) so one such mesh does not hold its memory for the rest of the run.
class ScratchLease {
 public:
  ScratchLease() : s_(held()) {}
  ~ScratchLease() {
    if (s_.nodes.capacity() > (size_t(1) << 16)) s_ = Scratch{};
  }
  Scratch& get() { return s_; }

 private:
  static Scratch& held() {
    thread_local Scratch s;
    return s;
  }
  Scratch& s_;
};

// The bucket of value x: monotone in x (a rounded subtraction, a positive scale and a truncation), so a face
// with min < x ≤ max is in every bucket from that of its min to that of its max, the one of x among them.
size_t bucketOf(const FaceRanges& r, double x, size_t buckets) {
  const double u = (x - r.bucketLo) * r.bucketScale;
  if (!(u > 0)) return 0;
  return u >= double(buckets) ? buckets - 1 : size_t(u);
}

}  // namespace

void indexFaceRanges(FaceRanges& r) {
  r.bucketStart.clear();
  r.bucketFaces.clear();
  const size_t F = r.min.size();
  if (F == 0 || r.max.size() != F || F > std::numeric_limits<uint32_t>::max()) return;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, spans = 0;
  for (size_t f = 0; f < F; ++f) {
    if (std::isfinite(r.min[f])) lo = std::min(lo, r.min[f]);
    if (std::isfinite(r.max[f])) hi = std::max(hi, r.max[f]);
    if (r.max[f] - r.min[f] > 0) spans += r.max[f] - r.min[f];
  }
  // Buckets as wide as a face's mean span: a bucket then lists about twice the faces a value straddles, and
  // a face sits in about two buckets. Fewer while the spans would list more than 8 entries a face.
  const double span = hi - lo;
  const double perSpan = span * double(F) / spans;
  size_t K = perSpan >= 1 ? size_t(std::min(perSpan, double(std::min<size_t>(4096, F)))) : 1;
  if (!(span > 0) || !std::isfinite(span)) K = 1;
  for (;; K /= 2) {
    r.bucketLo = lo;
    r.bucketScale = K > 1 ? double(K) / span : 0;
    if (K == 1) break;
    size_t entries = 0;
    for (size_t f = 0; f < F; ++f) {
      const size_t a = bucketOf(r, r.min[f], K), b = bucketOf(r, r.max[f], K);
      entries += b >= a ? b - a + 1 : 0;
    }
    if (entries <= 8 * F) break;
  }
  // Counting sort into buckets, faces in increasing order within each (the order a full scan visits them).
  std::vector<uint32_t> first(F), last(F);  // each face's bucket span (last < first: none)
  r.bucketStart.assign(K + 1, 0);
  for (size_t f = 0; f < F; ++f) {
    first[f] = uint32_t(bucketOf(r, r.min[f], K));
    last[f] = uint32_t(bucketOf(r, r.max[f], K));
    for (size_t k = first[f]; k <= last[f]; ++k) ++r.bucketStart[k + 1];
  }
  for (size_t k = 0; k < K; ++k) r.bucketStart[k + 1] += r.bucketStart[k];
  r.bucketFaces.resize(r.bucketStart[K]);
  std::vector<uint32_t> fill(r.bucketStart.begin(), r.bucketStart.end() - 1);
  for (size_t f = 0; f < F; ++f)
    for (size_t k = first[f]; k <= last[f]; ++k) r.bucketFaces[fill[k]++] = uint32_t(f);
}

FaceRanges faceRanges(const PolyMesh& mesh, const Eigen::VectorXd& field) {
  FaceRanges r;
  if (size_t(field.size()) != mesh.vertexCount()) return r;
  const size_t F = mesh.faceCount();
  r.min.resize(F);
  r.max.resize(F);
  for (size_t f = 0; f < F; ++f) {
    const uint32_t* v = mesh.face(f);
    double lo = field[v[0]], hi = lo;
    for (size_t i = 1; i < mesh.faceSize(f); ++i) {
      lo = std::min(lo, field[v[i]]);
      hi = std::max(hi, field[v[i]]);
    }
    r.min[f] = lo;
    r.max[f] = hi;
  }
  return r;
}

std::vector<Isoline> traceIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value) {
  return traceIsolines(mesh, field, value, faceRanges(mesh, field));
}

std::vector<Isoline> traceIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value,
                                   const FaceRanges& ranges) {
  std::vector<Isoline> out;
  const size_t F = mesh.faceCount();
  if (size_t(field.size()) != mesh.vertexCount() || !std::isfinite(value)) return out;
  if (ranges.min.size() != F || ranges.max.size() != F) return traceIsolines(mesh, field, value);

  ScratchLease lease;
  Scratch& sc = lease.get();
  std::vector<Node>& nodes = sc.nodes;
  std::vector<Seg>& segs = sc.segs;
  std::vector<int>& spokeNode = sc.spokeNode;  // per corner of the current face
  EdgeNodes& edgeNodes = sc.edgeNodes;
  nodes.clear();
  segs.clear();
  // The faces to test, in increasing order: all of them, or the bucket of `value` (a superset of the straddled).
  const uint32_t* candidates = nullptr;
  size_t count = F;
  const size_t K = ranges.bucketStart.size() >= 2 ? ranges.bucketStart.size() - 1 : 0;
  if (K > 0 && ranges.bucketStart.back() == ranges.bucketFaces.size()) {
    const size_t b = bucketOf(ranges, value, K);
    candidates = ranges.bucketFaces.data() + ranges.bucketStart[b];
    count = ranges.bucketStart[b + 1] - ranges.bucketStart[b];
  }
  for (size_t q = 0; q < count; ++q) {
    const size_t f = candidates ? candidates[q] : q;
    // Straddled iff some corner is below (min < value) and some is above (max ≥ value).
    if (!(ranges.min[f] < value && ranges.max[f] >= value)) continue;
    const uint32_t* v = mesh.face(f);
    const uint32_t n = uint32_t(mesh.faceSize(f));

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
      const uint32_t j = i + 1 == n ? 0 : i + 1;
      const bool ai = field[v[i]] >= value, aj = field[v[j]] >= value;
      if (ai == aj && ai == aboveC) continue;
      int ends[2], k = 0;
      if (spokeNode[i] >= 0) ends[k++] = spokeNode[i];
      if (spokeNode[j] >= 0) ends[k++] = spokeNode[j];
      if (ai != aj) {
        // One node per crossed edge, made by the first face to cross it (in the canonical direction, lower
        // vertex index first: the point does not depend on the face).
        const uint32_t a = std::min(v[i], v[j]), b = std::max(v[i], v[j]);
        int id = edgeNodes.find(a, b);
        if (id < 0) {
          Node nd;
          nd.a = a;
          nd.b = b;
          const double fa = field[nd.a], fb = field[nd.b];
          nd.t = (value - fa) / (fb - fa);
          nd.p = (1 - nd.t) * mesh.positions[nd.a] + nd.t * mesh.positions[nd.b];
          id = int(nodes.size());
          nodes.push_back(nd);
          edgeNodes.add(a, b, id);
        }
        ends[k++] = id;
      }
      if (k != 2) continue;  // cannot happen: a straddled triangle crosses exactly two of its edges
      segs.push_back(Seg{{ends[0], ends[1]}, uint32_t(f), i});
    }
  }
  edgeNodes.clear();  // before any return: the next trace starts with an empty table
  if (segs.empty()) return out;

  for (size_t s = 0; s < segs.size(); ++s) {
    for (int e = 0; e < 2; ++e) {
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
    std::vector<Vec3>& walk = sc.points;  // the walk's points, before repeats are removed
    std::vector<SurfacePoint>& walkWhere = sc.where;
    walk.clear();
    walkWhere.clear();
    int node = startNode, s = startSeg;
    for (size_t guard = 0; guard <= segs.size(); ++guard) {
      segs[s].used = true;
      walk.push_back(nodes[node].p);
      walkWhere.push_back(locate(mesh, nodes[node], segs[s].face, segs[s].corner));
      const int next = otherNode(s, node);
      const int t = otherSeg(next, s);
      if (closed && t == startSeg) break;
      if (t < 0 || segs[t].used) {
        // End of an open curve: its last point lives in the triangle of the segment arriving there.
        walk.push_back(nodes[next].p);
        walkWhere.push_back(locate(mesh, nodes[next], segs[s].face, segs[s].corner));
        if (closed) iso.closed = false;  // only on broken (non-manifold) input
        break;
      }
      node = next;
      s = t;
    }

    // Remove repeated points (a level set through a vertex meets it on several edges and spokes). Keep the
    // last of a run: its triangle is the one of the segment leaving the run, so where[i] stays the triangle
    // of segment i → i+1.
    std::vector<Vec3>& pts = iso.points;
    std::vector<SurfacePoint>& wh = iso.where;
    const size_t m = walk.size();
    pts.reserve(m);
    wh.reserve(m);
    for (size_t i = 0; i < m; ++i) {
      const bool last = i + 1 == m;
      if (!last && walk[i] == walk[i + 1]) continue;
      if (last && iso.closed && m > 1 && !pts.empty() && walk[i] == pts.front()) continue;
      pts.push_back(walk[i]);
      wh.push_back(walkWhere[i]);
    }
    if (pts.empty()) {  // everything coincided: a single point
      pts.push_back(walk.back());
      wh.push_back(walkWhere.back());
    }
    out.push_back(std::move(iso));
  }
  return out;
}

std::vector<Isoline> tracePeriodicIsolines(const PolyMesh& mesh, const Eigen::VectorXd& field, double value) {
  if (size_t(field.size()) != mesh.vertexCount() || !std::isfinite(value)) return {};
  Eigen::VectorXd g(field.size());
  for (Eigen::Index v = 0; v < field.size(); ++v) {
    double x = field[v] - value + 0.5;
    x -= std::floor(x);
    g[v] = x;
  }
  FaceRanges ranges = faceRanges(mesh, g);
  for (size_t f = 0; f < ranges.min.size(); ++f)
    if (ranges.max[f] - ranges.min[f] > 0.5) ranges.min[f] = ranges.max[f] = 2.0;  // the seam: never straddled
  std::vector<Isoline> out = traceIsolines(mesh, g, 0.5, ranges);
  for (Isoline& iso : out) iso.value = value;
  return out;
}

}  // namespace hairtubes
