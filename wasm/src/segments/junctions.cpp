// Strands through junctions (segments.h, docs/method.md §3b): each segment's rings, the trunk's last ring cut
// into one cell per branch (power cells with areas in proportion to the branches' cross-sections), each cell's
// sub-tube continued into its branch, and the strands of every root-to-tip path.
#include <algorithm>
#include <cmath>

#include "hairtubes/detmath.h"
#include "hairtubes/fracture.h"
#include "hairtubes/rng.h"
#include "hairtubes/segments.h"

namespace hairtubes {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr uint64_t kBranchHairStream = 0x6272616e63680001ull;  // "branch": the inner-strand stream of a path

double polygonArea(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

// The part of convex polygon `p` where a·x ≤ b.
std::vector<Vec2> clipHalfPlane(const std::vector<Vec2>& p, const Vec2& a, double b) {
  std::vector<Vec2> out;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    const double du = a.dot(u) - b, dv = a.dot(v) - b;
    if (du <= 0) out.push_back(u);
    if ((du < 0 && dv > 0) || (du > 0 && dv < 0)) out.push_back(u + (du / (du - dv)) * (v - u));
  }
  return out;
}

// Power cell i: |x − sᵢ|² − wᵢ ≤ |x − sⱼ|² − wⱼ for every j, clipped from the n-gon by half-planes.
std::vector<Vec2> cellFor(size_t i, const std::vector<Vec2>& sites, const std::vector<double>& w,
                          const std::vector<Vec2>& ngon) {
  std::vector<Vec2> c = ngon;
  for (size_t j = 0; j < sites.size() && c.size() >= 3; ++j) {
    if (j == i) continue;
    const Vec2 a = 2.0 * (sites[j] - sites[i]);
    const double b = sites[j].squaredNorm() - sites[i].squaredNorm() + w[i] - w[j];
    c = clipHalfPlane(c, a, b);
  }
  if (c.size() < 3) c.clear();
  return c;
}

std::vector<std::vector<Vec2>> cellsFor(const std::vector<Vec2>& sites, const std::vector<double>& w,
                                        const std::vector<Vec2>& ngon) {
  std::vector<std::vector<Vec2>> cells;
  for (size_t i = 0; i < sites.size(); ++i) cells.push_back(cellFor(i, sites, w, ngon));
  return cells;
}

// Rings of `ring` rotated by `shift` samples (and reversed first when `reverse`).
void reorder(Ring& ring, int shift, bool reverse) {
  const int n = int(ring.points.size());
  std::vector<Vec3> pts(static_cast<size_t>(n));
  std::vector<SurfacePoint> where(ring.where.size());
  for (int i = 0; i < n; ++i) {
    int j = reverse ? (n - i) % n : i;
    j = (j + shift) % n;
    pts[size_t(i)] = ring.points[size_t(j)];
    if (!where.empty()) where[size_t(i)] = ring.where[size_t(j)];
  }
  ring.points = std::move(pts);
  ring.where = std::move(where);
}

std::vector<Vec3> centredScaled(const std::vector<Vec3>& p) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& x : p) c += x / double(p.size());
  double rms = 0;
  for (const Vec3& x : p) rms += (x - c).squaredNorm();
  rms = std::sqrt(rms / double(p.size()));
  std::vector<Vec3> out;
  for (const Vec3& x : p) out.push_back(rms > 0 ? Vec3((x - c) / rms) : Vec3(x - c));
  return out;
}

// A branch's direction seen from the trunk's last ring, as a site in pattern space: the ring samples pointing
// its way, weighted by cos², averaged and put at 0.55 of the way to the rim.
Vec2 siteToward(const Ring& last, const Vec3& target, int n) {
  const Vec3 c = last.centroid;
  Vec3 normal = loopVectorArea(last.points);
  normal = normal.norm() > 0 ? Vec3(normal.normalized()) : Vec3::Zero();
  Vec3 dir = target - c;
  dir -= normal * normal.dot(dir);
  Vec2 q = Vec2::Zero();
  if (dir.norm() > 0) {
    dir.normalize();
    for (int j = 0; j < n; ++j) {
      Vec3 u = last.points[size_t(j)] - c;
      if (!(u.norm() > 0)) continue;
      const double cosine = u.normalized().dot(dir);
      if (cosine > 0) q += cosine * cosine * patternPoint(1.0, kTwoPi * j / n, n);
    }
  }
  return q.norm() > 0 ? Vec2(0.55 * q.normalized()) : Vec2(Vec2::Zero());
}

// Hairs split by weight, largest remainder (ties: lowest index).
std::vector<int> splitHairs(int total, const std::vector<double>& weight) {
  double sum = 0;
  for (double w : weight) sum += w;
  std::vector<int> out(weight.size(), 0);
  std::vector<std::pair<double, size_t>> rest;
  int given = 0;
  for (size_t i = 0; i < weight.size(); ++i) {
    const double exact = sum > 0 ? total * weight[i] / sum : double(total) / double(weight.size());
    out[i] = int(std::floor(exact));
    given += out[i];
    rest.push_back({exact - out[i], i});
  }
  std::stable_sort(rest.begin(), rest.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t k = 0; given < total && k < rest.size(); ++k, ++given) out[rest[k].second]++;
  return out;
}

}  // namespace

std::vector<std::vector<Vec2>> powerCells(const std::vector<Vec2>& sites, const std::vector<double>& targets, int n) {
  std::vector<Vec2> ngon;
  for (int j = 0; j < n; ++j) ngon.push_back(patternPoint(1.0, kTwoPi * j / n, n));
  const double total = polygonArea(ngon);
  std::vector<double> w(sites.size(), 0.0);
  auto areaOf = [&](size_t i) {
    const std::vector<Vec2> c = cellFor(i, sites, w, ngon);
    return c.size() >= 3 ? polygonArea(c) : 0.0;
  };
  // Gauss–Seidel: each cell's area rises monotonically with its own weight, so bisect one weight at a time
  // (the others held) to its target; sweeps until every area is within 1e-9 of the n-gon's.
  for (int sweep = 0; sweep < 60; ++sweep) {
    const std::vector<std::vector<Vec2>> cells = cellsFor(sites, w, ngon);
    double err = 0;
    for (size_t i = 0; i < cells.size(); ++i)
      err = std::max(err, std::abs((cells[i].size() >= 3 ? polygonArea(cells[i]) : 0.0) - targets[i]));
    if (err <= 1e-9 * total) break;
    for (size_t i = 0; i < sites.size(); ++i) {
      double lo = w[i] - 8, hi = w[i] + 8;  // squared distances in the unit n-gon are below 4
      for (int it = 0; it < 60; ++it) {
        w[i] = 0.5 * (lo + hi);
        (areaOf(i) < targets[i] ? lo : hi) = w[i];
      }
      w[i] = 0.5 * (lo + hi);
    }
  }
  return cellsFor(sites, w, ngon);
}

Result<std::vector<RingSet>> buildSegmentRings(const SegmentTree& tree, const RingParams& params) {
  using R = Result<std::vector<RingSet>>;
  // The longest root-to-tip path, in distance from the root.
  std::vector<double> start(tree.segments.size(), 0);
  double longest = 0;
  for (const TubeSegment& s : tree.segments) {
    start[size_t(s.id)] = s.parent < 0 ? s.from : start[size_t(s.parent)];
    if (s.children.empty()) longest = std::max(longest, s.to - start[size_t(s.id)]);
  }
  std::vector<RingSet> out;
  for (const TubeSegment& s : tree.segments) {
    RingParams rp = params;
    if (!params.autoIsolines && longest > 0) {
      const double share = (s.to - s.from) / longest;
      rp.isolines = std::max(3, std::min(4096, int(std::lround(1 + (params.isolines - 1) * share))));
    }
    Result<RingSet> rings = buildRings(s.piece.mesh, s.field, rp);
    if (!rings.ok()) {
      Status st = rings.status;
      st.message = "tube " + std::to_string(s.piece.id) + ": segment " + std::to_string(s.id) + ": " + st.message;
      st.tube = s.piece.id;
      return R::failure(st);
    }
    out.push_back(std::move(rings.value));
  }
  return R::success(std::move(out));
}

Status buildBranchStrands(const SegmentTree& tree, const std::vector<RingSet>& rings, const StrandParams& params,
                          int tubeId, BranchStrands& out) {
  out = BranchStrands{};
  const size_t S = tree.segments.size();
  auto fail = [&](const std::string& m) {
    return Status::error(StatusCode::Internal, "tube " + std::to_string(tubeId) + ": branching strands: " + m, tubeId);
  };
  if (rings.size() != S || S == 0) return fail("rings do not match the segments");
  const int n = int(rings[0].rings.empty() ? 0 : rings[0].rings[0].points.size());
  for (const RingSet& rs : rings)
    for (const Ring& r : rs.rings)
      if (int(r.points.size()) != n) return fail("segments' rings differ in size");
  try {
    std::vector<RingSet> path(S);
    std::vector<std::vector<Vec2>> parentPattern(S);  // per non-root segment: its samples in the parent path's chart
    std::vector<int> hairs(S, 0);
    for (const TubeSegment& s : tree.segments) {
      const size_t i = size_t(s.id);
      if (s.parent < 0) {
        path[i] = rings[i];
        hairs[i] = params.hairsPerTube;
      }
      if (s.children.empty()) continue;
      const Ring& last = path[i].rings.back();
      std::vector<Vec2> sites;
      std::vector<double> area;
      for (int c : s.children) {
        sites.push_back(siteToward(last, rings[size_t(c)].rings[0].centroid, n));
        const double a = loopVectorArea(rings[size_t(c)].rings[0].points).norm();
        area.push_back(a > 0 ? a : 1.0);
      }
      // Coincident sites (branches in one direction): spread them around the rim in child order.
      for (size_t a = 0; a < sites.size(); ++a)
        for (size_t b = 0; b < a; ++b)
          if ((sites[a] - sites[b]).norm() < 1e-6)
            sites[a] = 0.55 * patternPoint(1.0, kTwoPi * double(a) / double(sites.size()), n);
      double total = 0;
      for (double a : area) total += a;
      std::vector<Vec2> ngon;
      for (int j = 0; j < n; ++j) ngon.push_back(patternPoint(1.0, kTwoPi * j / n, n));
      const double ngonArea = polygonArea(ngon);
      std::vector<double> targets;
      for (double a : area) targets.push_back(ngonArea * a / total);
      CellPattern pattern;
      pattern.n = n;
      pattern.sites = sites;
      pattern.cells = powerCells(sites, targets, n);
      auto starved = [&](const std::vector<Vec2>& c) { return c.size() < 3 || !(polygonArea(c) > 1e-9 * ngonArea); };
      if (std::any_of(pattern.cells.begin(), pattern.cells.end(), starved)) {
        // Many branches crowding one side: the same angular order, spread evenly round the rim, always has room.
        std::vector<size_t> order(sites.size());
        for (size_t k = 0; k < order.size(); ++k) order[k] = k;
        auto angle = [&](size_t k) { return det::atan2(sites[k].y(), sites[k].x()); };
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return angle(a) < angle(b); });
        for (size_t r = 0; r < order.size(); ++r)
          sites[order[r]] = 0.55 * patternPoint(1.0, kTwoPi * double(r) / double(order.size()), n);
        pattern.sites = sites;
        pattern.cells = powerCells(sites, targets, n);
      }
      FractureParams whole;  // sub-tubes exactly the cells: no separation, no taper
      whole.separation = 0;
      whole.taper = 0;
      std::vector<SubTube> subs = buildSubTubes(path[i], pattern, whole);
      const std::vector<int> share = splitHairs(hairs[i], area);
      for (size_t k = 0; k < s.children.size(); ++k) {
        const size_t c = size_t(s.children[k]);
        hairs[c] = share[k];
        const SubTube* sub = nullptr;
        for (const SubTube& st : subs)
          if (st.cell == int(k)) sub = &st;
        if (!sub) return fail("junction of segment " + std::to_string(s.id) + ": branch " + std::to_string(c) + " got no cell");
        parentPattern[c] = sub->rootPattern;
        RingSet p = sub->rings;
        RingSet child = rings[c];
        // Continue the cell's chart into the branch: same winding, best cyclic start.
        const std::vector<Vec3> from = centredScaled(p.rings.back().points);
        std::vector<Vec3> to = centredScaled(child.rings[0].points);
        const bool reverse = loopVectorArea(from).dot(loopVectorArea(to)) < 0;
        if (reverse) {
          Ring tmp;
          tmp.points = to;
          reorder(tmp, 0, true);
          to = tmp.points;
        }
        const int shift = int(std::lround(bestCyclicShift(from, to))) % n;
        for (Ring& r : child.rings) {
          reorder(r, shift, reverse);
          r.centroid = Vec3::Zero();
          for (const Vec3& q : r.points) r.centroid += q / double(n);
        }
        for (Ring& r : child.rings) {
          p.medialAxis.push_back(r.centroid);
          p.rings.push_back(std::move(r));
        }
        path[c] = std::move(p);
      }
    }
    // Root attributes come from each root segment's ring 0.
    std::vector<std::vector<RootAttribute>> rootAttr(S);
    for (const TubeSegment& s : tree.segments)
      if (s.parent < 0) rootAttr[size_t(s.id)] = outerRootAttributes(s.piece.mesh, rings[size_t(s.id)].rings[0]);
    out.segmentStrands = hairs;
    int pathIndex = 0;
    for (const TubeSegment& s : tree.segments) {
      if (!s.children.empty()) continue;
      const size_t i = size_t(s.id);
      int root = s.id;
      while (tree.segments[size_t(root)].parent >= 0) root = tree.segments[size_t(root)].parent;
      const bool throughJunction = root != s.id;
      StrandParams sp = params;
      sp.hairsPerTube = hairs[i];
      if (throughJunction) sp.project = false;  // the path leaves the surface at its junctions
      if (pathIndex > 0) sp.seed = mixSeed(params.seed ^ kBranchHairStream, uint64_t(pathIndex));
      StrandSet set;
      if (hairs[i] > 0) {
        buildStrandsInto(set, tree.segments[size_t(root)].piece.mesh, path[i], sp, tubeId);
        if (set.strands != hairs[i]) return fail("segment " + std::to_string(s.id) + ": could not build its strands");
        for (int k = 0; k < set.strands; ++k) {
          double r = set.r[size_t(k)], theta = set.theta[size_t(k)];
          if (throughJunction) {
            Vec2 q = patternPoint(r, theta, n);
            for (int c = s.id; tree.segments[size_t(c)].parent >= 0; c = tree.segments[size_t(c)].parent) {
              const std::vector<Vec2>& rp = parentPattern[size_t(c)];
              Vec2 qc = Vec2::Zero();
              for (const Vec2& x : rp) qc += x / double(rp.size());
              double rr, tt;
              patternCoordinates(q, n, rr, tt);
              const RingPosition at = ringPosition(tt, n);
              q = qc + rr * (((1 - at.f) * rp[size_t(at.j0)] + at.f * rp[size_t(at.j1)]) - qc);
            }
            patternCoordinates(q, n, r, theta);
            r = std::min(1.0, r);
            set.r[size_t(k)] = float(r);
            set.theta[size_t(k)] = float(theta) < float(kTwoPi) ? float(theta) : 0.0f;
            set.flags[size_t(k)] |= kStrandBranch;
            const RootAttribute a = innerRootAttribute(rootAttr[size_t(root)], r, theta);
            set.rootUV[size_t(k) * 2] = float(a.uv.x());
            set.rootUV[size_t(k) * 2 + 1] = float(a.uv.y());
            for (int d = 0; d < 3; ++d) set.color[size_t(k) * 3 + size_t(d)] = float(a.color[d]);
          }
          set.clump[size_t(k)] = uint32_t(pathIndex);
        }
      }
      out.paths.push_back(std::move(set));
      out.tipSegment.push_back(s.id);
      ++pathIndex;
    }
  } catch (const std::bad_alloc&) {
    out = BranchStrands{};
    return fail("out of memory");
  }
  return Status::success();
}

}  // namespace hairtubes
