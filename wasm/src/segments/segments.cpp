// Segmenting a branching piece into simple tubes (segments.h, docs/method.md §3b): the root, the distance from
// it, the tree of band pieces, and the exact cut along the level curves that bound each junction.
#include "hairtubes/segments.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <functional>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "hairtubes/geodesic.h"
#include "hairtubes/isolines.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/spectral.h"

namespace hairtubes {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;
// A dead end shorter than its base radius is a bump (or a hub's far side), not a lock; a stub any longer is a lock
// (short spikes of stylised hair are).
constexpr double kNubFactor = 1.0;
// Within a segment every closed loop but its level's longest is a bump's (a dead end shorter than its radius, or
// the noise of the distance on an irregular mesh), not a cross-section: segments keep only the longest
// (TubeField::smallLoops = 1), and the strands pass the bump by.
constexpr double kSmallLoop = 1.0;
// A closed piece roots at a trunk end when that end is this much thicker than every other end.
constexpr double kDominantTrunk = 1.5;

// The surface as triangles: a triangle stays, an n-gon is fanned around its corner average (carrying the
// average value), exactly as isolines.h traces it. Vertex ids ≥ V are face centres (V + face).
struct Fan {
  size_t V = 0;
  std::vector<std::array<uint32_t, 3>> tri;
  std::vector<uint32_t> faceOf;      // per triangle
  std::vector<uint32_t> firstTri;    // per face, #F + 1
  std::vector<Vec3> position;        // per extended vertex
  std::vector<double> value;         // per extended vertex
};

Fan fanOf(const PolyMesh& mesh, const Eigen::VectorXd& d) {
  Fan fan;
  fan.V = mesh.vertexCount();
  fan.position = mesh.positions;
  fan.value.assign(d.data(), d.data() + d.size());
  fan.position.resize(fan.V + mesh.faceCount(), Vec3::Zero());
  fan.value.resize(fan.V + mesh.faceCount(), 0.0);
  fan.firstTri.push_back(0);
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* c = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    Vec3 p = Vec3::Zero();
    double v = 0;
    for (size_t i = 0; i < n; ++i) {
      p += mesh.positions[c[i]];
      v += d[Eigen::Index(c[i])];
    }
    fan.position[fan.V + f] = p / double(n);
    fan.value[fan.V + f] = v / double(n);
    if (n == 3) {
      fan.tri.push_back({c[0], c[1], c[2]});
      fan.faceOf.push_back(uint32_t(f));
    } else {
      for (size_t i = 0; i < n; ++i) {
        fan.tri.push_back({uint32_t(fan.V + f), c[i], c[(i + 1) % n]});
        fan.faceOf.push_back(uint32_t(f));
      }
    }
    fan.firstTri.push_back(uint32_t(fan.tri.size()));
  }
  return fan;
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the lowest id is the root: deterministic
  }
};

// Levels ℓ_1 < … < ℓ_{K−1} over (0, dmax); band b holds values in [ℓ_b, ℓ_{b+1}) (a value equal to a level is
// above it, as isolines.h). Each level is nudged within ±30 % of a band toward the value farthest from every
// vertex value, so the cut leaves no sliver faces.
std::vector<double> chooseLevels(const std::vector<double>& values, double dmax, int K) {
  std::vector<double> sorted(values);
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> levels;
  const double w = dmax / K;
  for (int b = 1; b < K; ++b) {
    double best = b * w, bestGap = -1;
    for (double off : {0.0, 0.1, -0.1, 0.2, -0.2, 0.3, -0.3}) {
      const double l = (b + off) * w;
      const auto it = std::lower_bound(sorted.begin(), sorted.end(), l);
      double gap = HUGE_VAL;
      if (it != sorted.end()) gap = std::min(gap, *it - l);
      if (it != sorted.begin()) gap = std::min(gap, l - *(it - 1));
      if (gap > bestGap * 1.5) {  // prefer the nominal level unless clearly better
        bestGap = gap;
        best = l;
      }
    }
    levels.push_back(best);
  }
  return levels;
}

int bandOf(const std::vector<double>& levels, double x) {
  return int(std::upper_bound(levels.begin(), levels.end(), x) - levels.begin());
}

// The band pieces of the surface and the tree they form.
struct Reeb {
  std::vector<double> levels;        // ℓ_1 … ℓ_{K−1}
  std::vector<uint32_t> nodeBase;    // per triangle: its first node; node (t, b) = nodeBase[t] + b − bandLo[t]
  std::vector<int> bandLo, bandHi;   // per triangle
  std::vector<uint32_t> comp;        // per node: its component (dense id)
  struct Comp {
    int band = 0;
    double lowerLength = 0;          // length of the level curve below it
    double maxValue = 0;
    std::vector<int> lower, upper;   // adjacent components across its lower / upper level
  };
  std::vector<Comp> comps;
  int root = -1;                     // the component holding the sources
  std::vector<int> owner;            // per component: the rooted piece a pit joined, −1 for rooted pieces
  uint32_t node(size_t t, int b) const { return nodeBase[t] + uint32_t(b - bandLo[t]); }
};

// Where level ℓ crosses edge p–q (one side below, the other at or above): ids ordered, so both faces agree.
double crossingParameter(double vp, double vq, double level) { return (level - vp) / (vq - vp); }

Result<Reeb> buildReeb(const Fan& fan, double dmax, int K, const std::vector<uint32_t>& sources, int tubeId) {
  auto fail = [&](const std::string& m) {
    return Result<Reeb>::failure(
        Status::error(StatusCode::UnsupportedTopology, "tube " + std::to_string(tubeId) + ": branching: " + m, tubeId));
  };
  Reeb g;
  g.levels = chooseLevels(std::vector<double>(fan.value.begin(), fan.value.begin() + long(fan.V)), dmax, K);
  const size_t T = fan.tri.size();
  g.nodeBase.resize(T + 1);
  g.bandLo.resize(T);
  g.bandHi.resize(T);
  uint32_t nodes = 0;
  for (size_t t = 0; t < T; ++t) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (uint32_t v : fan.tri[t]) {
      lo = std::min(lo, fan.value[v]);
      hi = std::max(hi, fan.value[v]);
    }
    g.bandLo[t] = bandOf(g.levels, lo);
    g.bandHi[t] = bandOf(g.levels, hi);
    g.nodeBase[t] = nodes;
    nodes += uint32_t(g.bandHi[t] - g.bandLo[t] + 1);
  }
  g.nodeBase[T] = nodes;
  UnionFind uf(nodes);
  // Triangles sharing an edge share every band the edge passes through.
  std::unordered_map<uint64_t, uint32_t> edgeTri;
  edgeTri.reserve(T * 3);
  for (size_t t = 0; t < T; ++t) {
    for (int e = 0; e < 3; ++e) {
      uint32_t a = fan.tri[t][size_t(e)], b = fan.tri[t][size_t((e + 1) % 3)];
      if (a > b) std::swap(a, b);
      const uint64_t key = (uint64_t(a) << 32) | b;
      auto [it, fresh] = edgeTri.emplace(key, uint32_t(t));
      if (fresh) continue;
      const size_t u = it->second;
      const int b0 = bandOf(g.levels, std::min(fan.value[a], fan.value[b]));
      const int b1 = bandOf(g.levels, std::max(fan.value[a], fan.value[b]));
      for (int band = b0; band <= b1; ++band) uf.unite(g.node(u, band), g.node(t, band));
    }
  }
  std::vector<int> dense(nodes, -1);
  g.comp.resize(nodes);
  for (size_t t = 0; t < T; ++t) {
    for (int b = g.bandLo[t]; b <= g.bandHi[t]; ++b) {
      const uint32_t r = uf.find(g.node(t, b));
      if (dense[r] < 0) {
        dense[r] = int(g.comps.size());
        g.comps.push_back({});
        g.comps.back().band = b;
      }
      g.comp[g.node(t, b)] = uint32_t(dense[r]);
    }
  }
  // Adjacency across each level a triangle straddles, the level curve's length, and each piece's top value.
  for (size_t t = 0; t < T; ++t) {
    const auto& v = fan.tri[t];
    double hi = -HUGE_VAL;
    for (uint32_t x : v) hi = std::max(hi, fan.value[x]);
    for (int b = g.bandLo[t]; b <= g.bandHi[t]; ++b) {
      Reeb::Comp& c = g.comps[g.comp[g.node(t, b)]];
      const double top = size_t(b) < g.levels.size() ? std::min(hi, g.levels[size_t(b)]) : hi;
      c.maxValue = std::max(c.maxValue, top);
    }
    for (int b = g.bandLo[t] + 1; b <= g.bandHi[t]; ++b) {
      const double level = g.levels[size_t(b - 1)];
      Vec3 pts[2];
      int k = 0;
      for (int e = 0; e < 3 && k < 2; ++e) {
        uint32_t p = v[size_t(e)], q = v[size_t((e + 1) % 3)];
        if (p > q) std::swap(p, q);
        const bool pb = fan.value[p] < level, qb = fan.value[q] < level;
        if (pb == qb) continue;
        const double s = crossingParameter(fan.value[p], fan.value[q], level);
        pts[k++] = fan.position[p] + s * (fan.position[q] - fan.position[p]);
      }
      const int below = int(g.comp[g.node(t, b - 1)]), above = int(g.comp[g.node(t, b)]);
      g.comps[size_t(above)].lowerLength += k == 2 ? (pts[1] - pts[0]).norm() : 0.0;
      auto add = [](std::vector<int>& list, int x) {
        if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
      };
      add(g.comps[size_t(below)].upper, above);
      add(g.comps[size_t(above)].lower, below);
    }
  }
  for (auto& c : g.comps) {
    std::sort(c.lower.begin(), c.lower.end());
    std::sort(c.upper.begin(), c.upper.end());
  }
  // The root piece: the band-0 piece around the first source.
  for (size_t t = 0; t < T && g.root < 0; ++t)
    for (uint32_t x : fan.tri[t])
      if (!sources.empty() && x == sources[0]) g.root = int(g.comp[g.node(t, g.bandLo[t])]);
  if (g.root < 0) return fail("the root has no faces");
  // Pits: pieces the root does not reach going up (a dent, or noise, where d has a second local minimum). Each
  // such set joins the first rooted piece above it; what is left is a tree unless a level set truly merges.
  const size_t C = g.comps.size();
  std::vector<char> rooted(C, 0);
  std::vector<int> stack{g.root};
  rooted[size_t(g.root)] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    for (int u : g.comps[size_t(c)].upper)
      if (!rooted[size_t(u)]) {
        rooted[size_t(u)] = 1;
        stack.push_back(u);
      }
  }
  g.owner.assign(C, -1);
  for (size_t i = 0; i < C; ++i) {
    if (!rooted[i]) continue;
    for (int low : g.comps[i].lower) {
      if (rooted[size_t(low)] || g.owner[size_t(low)] >= 0) continue;
      std::vector<int> pit{low};  // the whole unrooted set around `low`
      g.owner[size_t(low)] = int(i);
      while (!pit.empty()) {
        const int c = pit.back();
        pit.pop_back();
        for (const std::vector<int>* side : {&g.comps[size_t(c)].lower, &g.comps[size_t(c)].upper})
          for (int x : *side)
            if (!rooted[size_t(x)] && g.owner[size_t(x)] < 0) {
              g.owner[size_t(x)] = int(i);
              pit.push_back(x);
            }
      }
    }
  }
  for (size_t i = 0; i < C; ++i) {
    auto& low = g.comps[i].lower;
    low.erase(std::remove_if(low.begin(), low.end(), [&](int x) { return !rooted[size_t(x)]; }), low.end());
    if (!rooted[i]) g.comps[i].upper.clear();  // an absorbed piece is no one's parent
  }
  for (size_t i = 0; i < C; ++i) {
    const Reeb::Comp& c = g.comps[i];
    const double at = c.band > 0 ? g.levels[size_t(c.band - 1)] : 0.0;
    if (rooted[i] && int(i) != g.root && c.lower.empty())
      return fail("a piece near d = " + std::to_string(at) + " is reached from no other (internal)");
    if (c.lower.size() > 1)
      return fail("level sets merge again near d = " + std::to_string(at) +
                  ": the piece has a handle (genus ≥ 1) as well as branches; cut the handle or split the piece");
  }
  return Result<Reeb>::success(std::move(g));
}

// The tree of segments and junction regions over the band pieces.
struct Layout {
  std::vector<int> group;              // per component: segment id ≥ 0, or −1 − region
  struct Seg {
    std::vector<int> comps;
    int parent = -1;
    std::vector<int> children;
  };
  std::vector<Seg> segs;
  std::vector<std::vector<int>> regions;  // components of each junction region (or the hub)
  std::vector<int> regionBranches;        // per region: segments starting at it
  int junctions = 0;
  bool rootIsRegion = false;
};

Layout layOut(const Reeb& g, double bandWidth) {
  const size_t C = g.comps.size();
  // Bottom-up (bands descend): which children are real branches, and whether a subtree is a plain chain.
  std::vector<int> order(C);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return g.comps[size_t(a)].band > g.comps[size_t(b)].band; });
  std::vector<double> subMax(C, 0);
  std::vector<char> chain(C, 1), nub(C, 0), bump(C, 0);
  std::vector<std::vector<int>> kids(C);
  for (int c : order) {
    const Reeb::Comp& k = g.comps[size_t(c)];
    subMax[size_t(c)] = k.maxValue;
    for (int u : k.upper) {
      subMax[size_t(c)] = std::max(subMax[size_t(c)], subMax[size_t(u)]);
      const double base = g.comps[size_t(u)].band > 0 ? g.levels[size_t(g.comps[size_t(u)].band - 1)] : 0.0;
      const double radius = g.comps[size_t(u)].lowerLength / kTwoPi;
      const double extent = subMax[size_t(u)] - base;
      // A tooth of a jagged open end is as short: within one band, nothing to hold rings.
      if (chain[size_t(u)] && (extent < kNubFactor * radius || extent < bandWidth)) {
        nub[size_t(u)] = 1;
        bump[size_t(c)] |= extent >= bandWidth ? 1 : 0;  // more than a tooth: its level sets are loops too
      } else {
        kids[size_t(c)].push_back(u);
      }
    }
    chain[size_t(c)] = kids[size_t(c)].size() <= 1 && (kids[size_t(c)].empty() || chain[size_t(kids[size_t(c)][0])]);
  }
  Layout L;
  L.group.assign(C, 0);
  // A junction: where the piece splits, or where a bump leaves the side of a tube (its band would give the
  // segment's field a second loop: a junction region with one branch, which the strands bridge).
  auto isJunction = [&](int c) { return kids[size_t(c)].size() >= 2 || (kids[size_t(c)].size() == 1 && bump[size_t(c)]); };
  // A nub's whole subtree joins the group of the piece it hangs from.
  std::function<void(int, int)> absorb = [&](int c, int group) {
    L.group[size_t(c)] = group;
    for (int u : g.comps[size_t(c)].upper) absorb(u, group);
  };
  auto absorbNubs = [&](int c, int group) {
    for (int u : g.comps[size_t(c)].upper)
      if (nub[size_t(u)]) absorb(u, group);
  };
  std::function<void(int, int)> startSegment;
  auto openRegion = [&](int first, int parentSeg) {
    const int region = int(L.regions.size());
    L.regions.push_back({});
    L.regionBranches.push_back(0);
    std::vector<int> stack{first}, starts;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      L.regions[size_t(region)].push_back(c);
      L.group[size_t(c)] = -1 - region;
      absorbNubs(c, -1 - region);
      for (auto it = kids[size_t(c)].rbegin(); it != kids[size_t(c)].rend(); ++it)
        (isJunction(*it) ? stack : starts).push_back(*it);
    }
    std::sort(starts.begin(), starts.end());
    for (int s : starts) {
      L.regionBranches[size_t(region)]++;
      startSegment(s, parentSeg);
    }
  };
  startSegment = [&](int first, int parentSeg) {
    const int id = int(L.segs.size());
    L.segs.push_back({});
    L.segs[size_t(id)].parent = parentSeg;
    if (parentSeg >= 0) L.segs[size_t(parentSeg)].children.push_back(id);
    int cur = first;
    for (;;) {
      L.segs[size_t(id)].comps.push_back(cur);
      L.group[size_t(cur)] = id;
      absorbNubs(cur, id);
      const std::vector<int>& next = kids[size_t(cur)];
      if (next.empty()) break;
      if (isJunction(next[0])) {
        L.junctions++;
        openRegion(next[0], id);
        break;
      }
      cur = next[0];
    }
  };
  // The root splits right away (a hub, a root loop at a fork); a bump there stays in the root segment, whose
  // field copes (harmonic from a root loop; from a pole, the harmonic fall-back of segmentField).
  if (kids[size_t(g.root)].size() >= 2) {
    L.rootIsRegion = true;
    openRegion(g.root, -1);
  } else {
    startSegment(g.root, -1);
  }
  for (size_t c = 0; c < C; ++c)
    if (g.owner[c] >= 0) L.group[c] = L.group[size_t(g.owner[c])];  // a pit: its piece's group
  return L;
}

// One clipped polygon corner: an extended vertex (original, face centre, or crossing) and its UV in this face.
struct Corner {
  uint32_t v;
  Vec2 uv;
};

}  // namespace

bool looksBranching(const Topology& topo, const Status& failure) {
  if (topo.boundaryLoops.size() >= 3) return true;
  // field.h's reasons read "level 0.271 has 2 closed loops and 0 open arcs"; rings.cpp's "level set 0.4 has
  // 2 curve(s), 0 open" (every curve closed).
  const std::string& m = failure.message;
  for (const char* phrase : {" closed loops", " curve(s), 0 open"})
    for (size_t at = m.find(phrase); at != std::string::npos; at = m.find(phrase, at + 1)) {
      size_t b = at;
      while (b > 0 && std::isdigit(static_cast<unsigned char>(m[b - 1]))) --b;
      if (b < at && std::stoi(m.substr(b, at - b)) >= 2) return true;
    }
  return false;
}

namespace {

struct Cutter {
  const PolyMesh& mesh;
  const Tube& tube;
  const Fan& fan;
  const Reeb& g;
  const Layout& L;
  // extended vertices beyond the fan's: crossings
  std::vector<Vec3> position;
  std::vector<double> value;
  std::vector<uint32_t> rep;          // representative original vertex
  std::vector<uint32_t> endA, endB;   // crossing: its edge's ends (extended ids), else itself
  std::vector<double> param;          // crossing: parameter from endA
  std::unordered_map<uint64_t, std::vector<std::pair<int, uint32_t>>> crossingId;  // edge -> (level, vertex)

  Cutter(const PolyMesh& m, const Tube& t, const Fan& f, const Reeb& r, const Layout& l)
      : mesh(m), tube(t), fan(f), g(r), L(l) {
    position = fan.position;
    value = fan.value;
    const size_t X = fan.position.size();
    rep.resize(X);
    endA.resize(X);
    endB.resize(X);
    param.assign(X, 0);
    for (size_t v = 0; v < X; ++v) {
      rep[v] = v < fan.V ? uint32_t(v) : mesh.face(v - fan.V)[0];
      endA[v] = endB[v] = uint32_t(v);
    }
  }

  uint32_t crossing(uint32_t p, uint32_t q, int level) {
    if (p > q) std::swap(p, q);
    const double l = g.levels[size_t(level - 1)];
    if (value[q] == l) return q;  // a vertex on the level is the crossing itself
    if (value[p] == l) return p;
    std::vector<std::pair<int, uint32_t>>& onEdge = crossingId[(uint64_t(p) << 32) | q];
    for (const auto& [lv, id] : onEdge)
      if (lv == level) return id;
    const double s = crossingParameter(value[p], value[q], l);
    const uint32_t id = uint32_t(position.size());
    position.push_back(position[p] + s * (position[q] - position[p]));
    value.push_back(l);
    rep.push_back(s < 0.5 ? rep[p] : rep[q]);
    endA.push_back(p);
    endB.push_back(q);
    param.push_back(s);
    onEdge.push_back({level, id});
    return id;
  }

  // Keep the part of a polygon below (keepBelow) or at/above level index `level`.
  std::vector<Corner> clip(const std::vector<Corner>& poly, int level, bool keepBelow) {
    std::vector<Corner> out;
    const double l = g.levels[size_t(level - 1)];
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
      const Corner& a = poly[i];
      const Corner& b = poly[(i + 1) % n];
      const bool aIn = (value[a.v] < l) == keepBelow, bIn = (value[b.v] < l) == keepBelow;
      if (aIn) out.push_back(a);
      if (aIn != bIn) {
        const uint32_t x = crossing(a.v, b.v, level);
        if (x == a.v || x == b.v) {
          const Corner& same = x == a.v ? a : b;
          if (out.empty() || out.back().v != same.v) out.push_back(same);
          continue;
        }
        const double s = (value[x] - value[a.v]) / (value[b.v] - value[a.v]);
        out.push_back({x, a.uv + s * (b.uv - a.uv)});
      }
    }
    // Drop repeated corners (a vertex on the level kept on both sides).
    std::vector<Corner> clean;
    for (const Corner& c : out)
      if (clean.empty() || clean.back().v != c.v) clean.push_back(c);
    while (clean.size() > 1 && clean.front().v == clean.back().v) clean.pop_back();
    return clean;
  }

  int groupOf(size_t t, int b) const { return L.group[g.comp[g.node(t, b)]]; }

  // Every face's pieces, by group: polygons of extended vertices with their UVs.
  std::map<int, std::vector<std::pair<uint32_t, std::vector<Corner>>>> cut() {
    std::map<int, std::vector<std::pair<uint32_t, std::vector<Corner>>>> out;
    const bool uv = !mesh.cornerUV.empty();
    for (size_t f = 0; f < mesh.faceCount(); ++f) {
      const uint32_t t0 = fan.firstTri[f], t1 = fan.firstTri[f + 1];
      bool split = false;
      const int g0 = groupOf(t0, g.bandLo[t0]);
      for (uint32_t t = t0; t < t1 && !split; ++t)
        for (int b = g.bandLo[t]; b <= g.bandHi[t]; ++b)
          if (groupOf(t, b) != g0) split = true;
      const uint32_t* c = mesh.face(f);
      const size_t n = mesh.faceSize(f);
      auto cornerUV = [&](size_t i) { return uv ? mesh.cornerUV[mesh.faceStart[f] + i] : Vec2(Vec2::Zero()); };
      if (!split) {
        std::vector<Corner> poly;
        for (size_t i = 0; i < n; ++i) poly.push_back({c[i], cornerUV(i)});
        out[g0].push_back({uint32_t(f), std::move(poly)});
        continue;
      }
      Vec2 centreUV = Vec2::Zero();
      for (size_t i = 0; i < n; ++i) centreUV += cornerUV(i) / double(n);
      for (uint32_t t = t0; t < t1; ++t) {
        std::vector<Corner> tri;
        if (n == 3) {
          for (size_t i = 0; i < 3; ++i) tri.push_back({c[i], cornerUV(i)});
        } else {
          const size_t i = t - t0;
          tri = {{uint32_t(fan.V + f), centreUV}, {c[i], cornerUV(i)}, {c[(i + 1) % n], cornerUV((i + 1) % n)}};
        }
        // Cut where the group changes between consecutive bands; each part belongs to one group.
        std::vector<Corner> rest = tri;
        int band = g.bandLo[t];
        for (int b = g.bandLo[t] + 1; b <= g.bandHi[t]; ++b) {
          if (groupOf(t, b) == groupOf(t, b - 1)) continue;
          std::vector<Corner> below = clip(rest, b, true);
          rest = clip(rest, b, false);
          if (below.size() >= 3) out[groupOf(t, band)].push_back({uint32_t(f), std::move(below)});
          band = b;
        }
        if (rest.size() >= 3) out[groupOf(t, band)].push_back({uint32_t(f), std::move(rest)});
      }
    }
    return out;
  }

  Vec3 colourOf(uint32_t x) const {
    if (x < fan.V) return mesh.vertexColor[x];
    if (x < fan.position.size()) {
      const size_t f = x - fan.V;
      Vec3 s = Vec3::Zero();
      for (size_t i = 0; i < mesh.faceSize(f); ++i) s += mesh.vertexColor[mesh.face(f)[i]];
      return s / double(mesh.faceSize(f));
    }
    return colourOf(endA[x]) + param[x] * (colourOf(endB[x]) - colourOf(endA[x]));
  }
};

// A segment's piece as a tube of its own, and each of its vertices' distance.
void assemblePiece(Cutter& cut, const std::vector<std::pair<uint32_t, std::vector<Corner>>>& faces, int tubeId,
                   Tube& piece, std::vector<double>& distance) {
  piece = Tube{};
  piece.id = tubeId;
  std::unordered_map<uint32_t, uint32_t> local;
  const bool uv = !cut.mesh.cornerUV.empty(), colour = !cut.mesh.vertexColor.empty();
  for (const auto& [f, poly] : faces) {
    std::vector<uint32_t> corners;
    for (const Corner& c : poly) {
      auto [it, fresh] = local.emplace(c.v, uint32_t(piece.mesh.positions.size()));
      if (fresh) {
        piece.mesh.positions.push_back(cut.position[c.v]);
        distance.push_back(cut.value[c.v]);
        const uint32_t r = cut.rep[c.v];  // a filled hole's vertex (past the tube's map) has no clean vertex
        piece.cleanVertex.push_back(r < cut.tube.cleanVertex.size() ? cut.tube.cleanVertex[r] : kNoClean);
        if (colour) piece.mesh.vertexColor.push_back(cut.colourOf(c.v));
      }
      corners.push_back(it->second);
      if (uv) piece.mesh.cornerUV.push_back(c.uv);
    }
    piece.mesh.addFace(corners);
    piece.cleanFace.push_back(f < cut.tube.cleanFace.size() ? cut.tube.cleanFace[f] : kNoClean);
  }
}

double loopMean(const std::vector<uint32_t>& loop, const std::vector<double>& d) {
  double s = 0;
  for (uint32_t v : loop) s += d[v];
  return loop.empty() ? 0.0 : s / double(loop.size());
}

Eigen::VectorXd normalised(const Eigen::VectorXd& v) {
  const double lo = v.minCoeff(), hi = v.maxCoeff();
  if (!(hi > lo)) return Eigen::VectorXd::Zero(v.size());
  return (v.array() - lo) / (hi - lo);
}

// A monotone reparameterisation of a field in [0,1]: each value becomes the fraction of the surface area (vertex
// masses as the lumped share of incident faces) below it. Same level sets, evenly spaced by area.
Eigen::VectorXd byArea(const PolyMesh& m, const Eigen::VectorXd& u) {
  std::vector<double> mass(m.vertexCount(), 0.0);
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const double a = faceVectorArea(m, f).norm() / double(m.faceSize(f));
    for (size_t i = 0; i < m.faceSize(f); ++i) mass[m.face(f)[i]] += a;
  }
  std::vector<Eigen::Index> order(size_t(u.size()));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return u[a] < u[b]; });
  double total = 0;
  for (double x : mass) total += x;
  Eigen::VectorXd out(u.size());
  double below = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    // Equal values share one rank, so ties stay ties (a loop held at one value stays one level set).
    size_t e = k;
    double group = 0;
    while (e < order.size() && u[order[e]] == u[order[k]]) group += mass[size_t(order[e++])];
    for (size_t i = k; i < e; ++i) out[order[i]] = total > 0 ? (below + 0.5 * group) / total : 0.0;
    below += group;
    k = e - 1;
  }
  return normalised(out);
}

// §3's test at 15 levels, then one closed loop at 47 more (a segment's rings are traced densely, and a short
// bump between two test levels must not reach the rings).
std::string segmentValidity(const PolyMesh& m, const Eigen::VectorXd& values) {
  const FaceRanges ranges = faceRanges(m, values);
  for (int i = 0; i < 62; ++i) {
    // §3's 15 test levels over [0.1, 0.9], and 47 more over [0.03, 0.97].
    const double level = i < 15 ? 0.1 + 0.8 * i / 14.0 : 0.03 + 0.94 * (i - 14) / 48.0;
    std::vector<Isoline> lines = traceIsolines(m, values, level, ranges);
    double longest = 0;
    for (const Isoline& l : lines)
      if (l.closed) longest = std::max(longest, l.length());
    int closed = 0, open = 0;
    for (const Isoline& l : lines)
      if (!(l.closed && l.length() < kSmallLoop * longest)) (l.closed ? closed : open)++;
    if (closed != 1 || open != 0) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "level %.3f has %d closed loops and %d open arcs", level, closed, open);
      return buf;
    }
  }
  return "";
}

// The field of one segment: harmonic between its two end loops, or the distance itself toward a closed end.
Status segmentField(TubeSegment& s, const std::vector<double>& d, const FieldParams& params) {
  const PolyMesh& m = s.piece.mesh;
  const auto& loops = s.topo.boundaryLoops;
  const std::string name = "tube " + std::to_string(s.piece.id) + ": segment " + std::to_string(s.id) + ": ";
  Eigen::VectorXd dv = Eigen::Map<const Eigen::VectorXd>(d.data(), Eigen::Index(d.size()));
  TubeField f;
  if (!s.topo.manifold() || loops.size() > 2 || s.topo.genus != 0)
    return Status::error(StatusCode::UnsupportedTopology,
                         name + "not a simple tube after the cut (" + std::to_string(loops.size()) +
                             " boundary loops, genus " + std::to_string(s.topo.genus) + ")",
                         s.piece.id);
  if (loops.size() == 2) {
    const bool firstIsRoot = loopMean(loops[0], d) <= loopMean(loops[1], d);
    const auto& rootLoop = loops[firstIsRoot ? 0 : 1];
    const auto& tipLoop = loops[firstIsRoot ? 1 : 0];
    Result<Eigen::VectorXd> h = harmonicField(buildOperators(m, params.lambda), rootLoop, tipLoop);
    if (!h.ok()) return Status::error(StatusCode::SolverFailed, name + h.status.message, s.piece.id);
    f.values = normalised(h.value);
    f.tubeClass = TubeClass::OpenBoth;
    f.source = "harmonic (segment)";
    f.endLoop[0] = rootLoop;
    f.endLoop[1] = tipLoop;
  } else {
    f.values = normalised(dv);
    f.source = "distance (segment)";
    if (loops.size() == 1) {
      const bool atRoot = loopMean(loops[0], d) <= 0.5 * (dv.minCoeff() + dv.maxCoeff());
      f.tubeClass = TubeClass::ClosedTip;
      f.openEnd = atRoot ? 0 : 1;
      f.endLoop[atRoot ? 0 : 1] = loops[0];
    } else {
      f.tubeClass = TubeClass::Closed;
    }
  }
  f.chosen = -1;
  std::string why = segmentValidity(m, f.values);
  if (!why.empty() && loops.size() == 1) {
    // A bump on the segment (an absorbed dead end) gives the distance a second loop there. A harmonic field
    // from the open end to the closed end's farthest vertex has no such loop (no interior extremum); it is
    // spread by area so that its levels are as evenly spaced along the segment as the distance's.
    const std::string first = f.source + ": " + why;
    Eigen::Index pole = 0;
    for (Eigen::Index v = 1; v < dv.size(); ++v)
      if (f.openEnd == 0 ? dv[v] > dv[pole] : dv[v] < dv[pole]) pole = v;
    const std::vector<uint32_t> poleSet{uint32_t(pole)};
    const Operators ops = buildOperators(m, params.lambda);
    Result<Eigen::VectorXd> h = f.openEnd == 0 ? harmonicField(ops, loops[0], poleSet) : harmonicField(ops, poleSet, loops[0]);
    if (h.ok()) {
      f.values = byArea(m, normalised(h.value));
      f.source = "harmonic to the pole (segment)";
      why = segmentValidity(m, f.values);
    }
    if (!why.empty()) why = first + "; " + f.source + ": " + (h.ok() ? why : h.status.message);
  }
  if (!why.empty()) return Status::error(StatusCode::NoValidField, name + (loops.size() == 1 ? "" : f.source + ": ") + why, s.piece.id);
  f.smallLoops = kSmallLoop;
  s.field = std::move(f);
  return Status::success();
}

struct Analysis {
  Fan fan;
  Reeb reeb;
  Layout layout;
  Eigen::VectorXd d;
  double dmax = 0;
};

// The tree of one distance field d (≥ 0, 0 on `sources`).
Result<Analysis> analyseField(const Tube& tube, Eigen::VectorXd d, const std::vector<uint32_t>& sources, int K) {
  Analysis a;
  a.d = std::move(d);
  a.dmax = a.d.maxCoeff();
  if (!(a.dmax > 0))
    return Result<Analysis>::failure(Status::error(StatusCode::NoValidField,
                                                   "tube " + std::to_string(tube.id) + ": branching: zero distance",
                                                   tube.id));
  a.fan = fanOf(tube.mesh, a.d);
  Result<Reeb> r = buildReeb(a.fan, a.dmax, K, sources, tube.id);
  if (!r.ok()) return Result<Analysis>::failure(r.status);
  a.reeb = std::move(r.value);
  a.layout = layOut(a.reeb, a.dmax / K);
  return Result<Analysis>::success(std::move(a));
}

// The tree of the heat-method distance from `sources`.
Result<Analysis> analyse(const Tube& tube, const Operators& ops, const std::vector<uint32_t>& sources, int K) {
  Result<Eigen::VectorXd> d = heatGeodesic(tube.mesh, ops, sources);
  if (!d.ok()) {
    Status s = d.status;
    s.message = "tube " + std::to_string(tube.id) + ": branching: distance from the root: " + s.message;
    s.tube = tube.id;
    return Result<Analysis>::failure(s);
  }
  return analyseField(tube, std::move(d.value), sources, K);
}

// A segment's thickness: the median level-curve length over its pieces (a piece with no curve below, the root,
// skipped). The median, so the part of an explored end that runs onto a hub does not count.
// `outer`: over the half at its free end only (the start of the explored root segment, the end of a tip), so an
// end that runs onto a hub before it reaches a junction is measured as the spike it is.
double segmentThickness(const Analysis& a, const Layout::Seg& s, int outer = 0) {
  std::vector<double> lengths;
  const size_t n = s.comps.size();
  const size_t from = outer > 0 ? n / 2 : 0, to = outer < 0 ? (n + 1) / 2 : n;
  for (size_t k = from; k < to; ++k) {
    const int c = s.comps[k];
    if (a.reeb.comps[size_t(c)].lowerLength > 0) lengths.push_back(a.reeb.comps[size_t(c)].lowerLength);
  }
  if (lengths.empty()) return 0.0;
  std::sort(lengths.begin(), lengths.end());
  return lengths[(lengths.size() - 1) / 2];
}

// Rooted at a hub's middle: the root segment and every non-tip segment below it shorter than its own diameter
// (the hub's surface between the spikes' bases) join the hub region; the segments leaving it become root
// segments, each a lock. Segment ids stay rootward-first.
void cutOutHub(Analysis& a) {
  Layout& L = a.layout;
  const Reeb& g = a.reeb;
  std::vector<char> hub(L.segs.size(), 0);
  for (size_t s = 0; s < L.segs.size(); ++s) {
    const Layout::Seg& sg = L.segs[s];
    if (sg.children.empty()) continue;
    if (sg.parent >= 0 && !hub[size_t(sg.parent)]) continue;
    const int first = sg.comps.front();
    const double base = g.comps[size_t(first)].band > 0 ? g.levels[size_t(g.comps[size_t(first)].band - 1)] : 0.0;
    double top = 0;
    for (int c : sg.comps) top = std::max(top, g.comps[size_t(c)].maxValue);
    if (sg.parent < 0 || top - base < segmentThickness(a, sg) / 3.14159265358979) hub[s] = 1;
  }
  const int region = int(L.regions.size());
  L.regions.push_back({});
  L.regionBranches.push_back(0);
  std::vector<int> renumber(L.segs.size(), -1);
  std::vector<Layout::Seg> kept;
  for (size_t s = 0; s < L.segs.size(); ++s) {
    if (hub[s]) continue;
    renumber[s] = int(kept.size());
    kept.push_back(L.segs[s]);
  }
  for (size_t c = 0; c < L.group.size(); ++c) {
    const int grp = L.group[c];
    if (grp >= 0 && hub[size_t(grp)]) {
      L.group[c] = -1 - region;
      L.regions[size_t(region)].push_back(int(c));
    } else if (grp >= 0) {
      L.group[c] = renumber[size_t(grp)];
    }
  }
  for (Layout::Seg& sg : kept) {
    if (sg.parent >= 0 && hub[size_t(sg.parent)]) {
      sg.parent = -1;
      L.regionBranches[size_t(region)]++;
    } else if (sg.parent >= 0) {
      sg.parent = renumber[size_t(sg.parent)];
    }
    for (int& c : sg.children) c = renumber[size_t(c)];
  }
  L.junctions = 0;
  for (const Layout::Seg& sg : kept) L.junctions += sg.children.empty() ? 0 : 1;
  L.junctions += 1;  // the hub
  L.segs = std::move(kept);
  L.rootIsRegion = true;
}

}  // namespace

Result<SegmentTree> segmentTube(const Tube& tube, const Topology& topo, const Operators& ops,
                                const FieldParams& fieldParams, const Vec3& tieHint, bool flip, int bands) {
  using R = Result<SegmentTree>;
  const PolyMesh& mesh = tube.mesh;
  const std::string name = "tube " + std::to_string(tube.id) + ": ";
  if (!topo.manifold() || topo.genus != 0)
    return R::failure(Status::error(StatusCode::UnsupportedTopology,
                                    name + "branching piece of genus " + std::to_string(topo.genus) +
                                        " (a ring or handle with branches): only a genus-0 piece is a tree of "
                                        "tubes; cut the ring open or split the branches off",
                                    tube.id));
  const int K = std::max(8, std::min(256, bands));
  SegmentTree tree;
  std::vector<uint32_t> sources;
  Vec3 hubCentre = Vec3::Zero();
  if (!topo.boundaryLoops.empty()) {
    // The widest open loop is the scalp side; within 10 %, the one nearer the groom centre.
    std::vector<size_t> order(topo.boundaryLoops.size());
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> width, near;
    for (const auto& loop : topo.boundaryLoops) {
      // Its vector area, not its length: a jagged cut (a segmentation's, a deleted cap's) inflates the length.
      std::vector<Vec3> pts;
      for (uint32_t v : loop) pts.push_back(mesh.positions[v]);
      width.push_back(loopVectorArea(pts).norm());
      Vec3 c = Vec3::Zero();
      for (uint32_t v : loop) c += mesh.positions[v] / double(loop.size());
      near.push_back((c - tieHint).norm());
    }
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      const double wa = width[a], wb = width[b];
      if (std::abs(wa - wb) > 0.1 * std::max(wa, wb)) return wa > wb;
      return near[a] < near[b];
    });
    sources = topo.boundaryLoops[order[flip && order.size() > 1 ? 1 : 0]];
    tree.root = "open loop";
  } else {
    // Closed: explore from the vertex farthest from the centroid, then root at a dominant trunk's end or the hub.
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& p : mesh.positions) centroid += p / double(mesh.vertexCount());
    uint32_t seed = 0;
    for (uint32_t v = 1; v < mesh.vertexCount(); ++v)
      if ((mesh.positions[v] - centroid).squaredNorm() > (mesh.positions[seed] - centroid).squaredNorm()) seed = v;
    Result<Analysis> first = analyse(tube, ops, {seed}, K);
    if (!first.ok()) return R::failure(first.status);
    const Analysis& a = first.value;
    // The ends: the seed's own segment (when the seed is not inside a hub) and every tip segment.
    struct End {
      int seg;
      double thickness;
    };
    std::vector<End> ends;
    for (size_t s = 0; s < a.layout.segs.size(); ++s) {
      const auto& sg = a.layout.segs[s];
      const bool explored = sg.parent < 0 && !a.layout.rootIsRegion;  // the seed's own end
      if (sg.children.empty() || explored) ends.push_back({int(s), segmentThickness(a, sg, explored ? -1 : 1)});
    }
    std::stable_sort(ends.begin(), ends.end(), [](const End& x, const End& y) { return x.thickness > y.thickness; });
    const bool dominant = ends.size() >= 2 && ends[0].thickness >= kDominantTrunk * ends[1].thickness;
    const bool trunk = a.layout.regions.empty() || (dominant != flip);
    if (trunk && !ends.empty()) {
      const auto& sg = a.layout.segs[size_t(ends[0].seg)];
      uint32_t tip = seed;
      if (!(sg.parent < 0 && !a.layout.rootIsRegion)) {  // a tip segment: its farthest vertex
        double best = -1;
        for (size_t t = 0; t < a.fan.tri.size(); ++t)
          for (int b = a.reeb.bandLo[t]; b <= a.reeb.bandHi[t]; ++b)
            if (a.layout.group[a.reeb.comp[a.reeb.node(t, b)]] == ends[0].seg)
              for (uint32_t v : a.fan.tri[t])
                if (v < a.fan.V && a.d[v] > best) {
                  best = a.d[v];
                  tip = v;
                }
      }
      if (a.layout.segs.size() == 1) {
        // No junction seen from the seed (what split the field was a bump): a simple closed tube, rooted at its
        // thicker end, as orientField roots one.
        const auto& comps = a.layout.segs[0].comps;
        auto third = [&](size_t from, size_t to) {
          std::vector<double> v;
          for (size_t k = from; k < to && k < comps.size(); ++k)
            if (a.reeb.comps[size_t(comps[k])].lowerLength > 0) v.push_back(a.reeb.comps[size_t(comps[k])].lowerLength);
          std::sort(v.begin(), v.end());
          return v.empty() ? 0.0 : v[v.size() / 2];
        };
        const size_t n = comps.size();
        if ((third(2 * n / 3, n) > third(0, n / 3)) != flip) {
          Eigen::Index far = 0;
          a.d.maxCoeff(&far);
          tip = uint32_t(far);
        }
      }
      sources = {tip};
      tree.root = "trunk end";
    } else {
      // The hub: explored again from its middle — the surface vertex nearest the centroid of every junction
      // region's vertices — so that every spike leaves it at about the same distance.
      std::vector<char> in(a.fan.V, 0);
      for (size_t t = 0; t < a.fan.tri.size(); ++t)
        for (int b = a.reeb.bandLo[t]; b <= a.reeb.bandHi[t]; ++b)
          if (a.layout.group[a.reeb.comp[a.reeb.node(t, b)]] < 0)
            for (uint32_t v : a.fan.tri[t])
              if (v < a.fan.V) in[v] = 1;
      Vec3 centre = Vec3::Zero();
      size_t count = 0;
      for (uint32_t v = 0; v < a.fan.V; ++v)
        if (in[v]) {
          centre += mesh.positions[v];
          ++count;
        }
      centre /= double(std::max<size_t>(count, 1));
      uint32_t middle = 0;
      for (uint32_t v = 1; v < mesh.vertexCount(); ++v)
        if ((mesh.positions[v] - centre).squaredNorm() < (mesh.positions[middle] - centre).squaredNorm()) middle = v;
      sources = {middle};
      hubCentre = centre;
      tree.root = "hub";
    }
  }

  Result<Analysis> analysed = Result<Analysis>::failure(Status::error(StatusCode::Internal, "not analysed"));
  if (tree.root == "hub") {
    // A hub's spikes radiate from it: the distance from its centre in space cuts each spike across where it leaves
    // the hub (a geodesic from one point of the hub reaches a spike's far side late, swallowing short spikes).
    Eigen::VectorXd d(Eigen::Index(mesh.vertexCount()));
    for (size_t v = 0; v < mesh.vertexCount(); ++v) d[Eigen::Index(v)] = (mesh.positions[v] - hubCentre).norm();
    Eigen::Index nearest = 0;
    const double lo = d.minCoeff(&nearest);
    analysed = analyseField(tube, (d.array() - lo).matrix(), {uint32_t(nearest)}, K);
  }
  if (!analysed.ok()) analysed = analyse(tube, ops, sources, K);  // and the geodesic from the hub's middle
  if (!analysed.ok()) return R::failure(analysed.status);
  Analysis& a = analysed.value;
  if (tree.root == "hub" && !a.layout.rootIsRegion && !a.layout.segs.empty() && !a.layout.segs[0].children.empty())
    cutOutHub(a);
  tree.distance = a.d;
  tree.junctions = a.layout.junctions;
  Cutter cutter(mesh, tube, a.fan, a.reeb, a.layout);
  auto pieces = cutter.cut();
  tree.segments.resize(a.layout.segs.size());
  for (size_t s = 0; s < a.layout.segs.size(); ++s) {
    TubeSegment& seg = tree.segments[s];
    seg.id = int(s);
    seg.parent = a.layout.segs[s].parent;
    seg.children = a.layout.segs[s].children;
    std::vector<double> d;
    assemblePiece(cutter, pieces[int(s)], tube.id, seg.piece, d);
    seg.topo = analyzeTopology(seg.piece.mesh);
    seg.from = *std::min_element(d.begin(), d.end());
    seg.to = *std::max_element(d.begin(), d.end());
    Status st = segmentField(seg, d, fieldParams);
    if (!st.ok()) return R::failure(st);
  }
  // Per tube vertex: the group of the band piece holding it.
  tree.vertexSegment.assign(a.fan.V, -1);
  for (size_t t = 0; t < a.fan.tri.size(); ++t)
    for (uint32_t v : a.fan.tri[t])
      if (v < a.fan.V) {
        const int grp = a.layout.group[a.reeb.comp[a.reeb.node(t, bandOf(a.reeb.levels, a.d[v]))]];
        tree.vertexSegment[v] = grp >= 0 ? grp : -1;
      }
  if (a.layout.rootIsRegion && tree.root == "open loop")
    tree.warnings.push_back(name + "the piece branches right at its root loop: each branch is a lock of its own");
  return R::success(std::move(tree));
}

}  // namespace hairtubes
