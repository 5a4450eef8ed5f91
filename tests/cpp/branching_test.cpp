// Branching pieces (segments.h, docs/method.md §3b): a Y fork (open root, closed, and a coarse jittered one),
// a 5-arm star, a binary tree, an artery bifurcation with three open ends and the pants fixture groom as trees
// of segments. For each: the strands stay inside, every branch of the true skeleton is covered, each strand runs
// from a root to a tip, and every junction conserves strands. Power cells hit their areas.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hairtubes/pipeline.h"
#include "hairtubes/segments.h"
#include "mesh_distance.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;
using tubegen::SkinSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Every boundary loop closed by a fan to its centroid, so that the winding number is defined.
PolyMesh capped(const PolyMesh& in) {
  PolyMesh m = in;
  m.cornerUV.clear();
  m.vertexColor.clear();
  for (const auto& loop : analyzeTopology(in).boundaryLoops) {
    Vec3 c = Vec3::Zero();
    for (uint32_t v : loop) c += in.positions[v] / double(loop.size());
    const uint32_t centre = uint32_t(m.positions.size());
    m.positions.push_back(c);
    // Boundary loops run against their faces' winding: the cap traverses each edge the other way.
    for (size_t i = 0; i < loop.size(); ++i) m.addFace({loop[(i + 1) % loop.size()], loop[i], centre});
  }
  return m;
}

double windingNumber(const PolyMesh& m, const Vec3& p) {
  double total = 0;
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    for (size_t i = 1; i + 1 < n; ++i) {
      const Vec3 a = m.positions[v[0]] - p, b = m.positions[v[i]] - p, d = m.positions[v[i + 1]] - p;
      const double la = a.norm(), lb = b.norm(), ld = d.norm();
      const double num = a.dot(b.cross(d));
      const double den = la * lb * ld + a.dot(b) * ld + b.dot(d) * la + d.dot(a) * lb;
      total += 2 * std::atan2(num, den);
    }
  }
  return total / (4 * kPi);
}

struct Groomed {
  json stats;
  StrandBuffers buffers;
};

Groomed groom(const PolyMesh& mesh, int hairs = 600, bool flip = false) {
  Pipeline p;
  EXPECT_TRUE(p.loadMesh(tubegen::toObj(mesh), "obj").ok());
  GroomParams params;
  params.strands.hairsPerTube = hairs;
  if (flip) params.flipAll = true;
  EXPECT_TRUE(p.setParams(params).ok());
  EXPECT_TRUE(p.run().ok());
  return {json::parse(p.statsJson()), p.buffers()};
}

// The true skeleton: points along every bone, less those beyond a cut (removed surface) or inside `exclude`.
struct SkeletonPoint {
  Vec3 p;
  double radius;
};
std::vector<SkeletonPoint> skeleton(const SkinSpec& spec, double excludeRadius = 0) {
  std::vector<SkeletonPoint> out;
  for (const auto& bone : spec.bones) {
    const double len = (bone.b - bone.a).norm();
    const int steps = int(std::ceil(len / 0.05));
    for (int k = 0; k <= steps && len > 0; ++k) {
      const double t = double(k) / steps;
      const Vec3 p = bone.a + t * (bone.b - bone.a);
      bool cut = false;
      for (const auto& c : spec.cuts) cut = cut || (p - c.point).dot(c.normal) > 0;
      if (cut || p.norm() < excludeRadius) continue;
      out.push_back({p, bone.ra + t * (bone.rb - bone.ra)});
    }
  }
  return out;
}

struct Expect {
  double tipTolerance;     // a strand's last point lies this near a tip segment's end
  double skeletonExclude;  // skeleton points nearer the origin are not hair (a star's hub)
  int roots;               // root segments (locks)
};

void expectTreeOfStrands(const PolyMesh& mesh, const SkinSpec* spec, const Expect& e, int hairs = 600) {
  const Groomed g = groom(mesh, hairs);
  ASSERT_EQ(g.stats["tubes"].size(), 1u);
  const json& tube = g.stats["tubes"][0];
  ASSERT_EQ(tube["status"], "ok") << tube.dump();
  EXPECT_EQ(tube["class"], "branching");
  ASSERT_TRUE(tube.contains("segments"));
  const json& graph = tube["segments"];
  const json& segs = graph["segments"];

  // Conservation: a root segment holds hairsPerTube, a segment the sum of its children; tips sum to the total.
  int roots = 0, tipSum = 0;
  for (const json& s : segs) {
    const int strands = s["strands"];
    EXPECT_GT(strands, 0) << "segment " << s["id"] << " has no strands";
    if (s["parent"] == -1) {
      ++roots;
      EXPECT_EQ(strands, hairs);
    }
    if (s["children"].empty()) {
      tipSum += strands;
    } else {
      int sum = 0;
      for (const json& c : s["children"]) sum += int(segs[size_t(c)]["strands"]);
      EXPECT_EQ(sum, strands) << "junction after segment " << s["id"];
    }
  }
  EXPECT_EQ(roots, e.roots);
  EXPECT_EQ(int(tube["strands"]), tipSum);
  EXPECT_EQ(int(tube["strands"]), roots * hairs);
  EXPECT_EQ(int(g.buffers.offsets.size()) - 1, tipSum);
  EXPECT_GE(int(graph["junctions"].size()), 1);

  // Each strand ends at a tip: its last point is near the end of some tip segment.
  std::vector<Vec3> tips;
  for (const json& s : segs)
    if (s["children"].empty()) tips.emplace_back(s["end"][0], s["end"][1], s["end"][2]);
  const auto& P = g.buffers.positions;
  const auto& off = g.buffers.offsets;
  int farFromTip = 0;
  for (size_t s = 0; s + 1 < off.size(); ++s) {
    const size_t last = off[s + 1] - 1;
    const Vec3 q(P[last * 3], P[last * 3 + 1], P[last * 3 + 2]);
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& t : tips) best = std::min(best, (q - t).norm());
    farFromTip += best > e.tipTolerance ? 1 : 0;
  }
  EXPECT_EQ(farFromTip, 0);

  // Inside: ≥ 99 % of the points (a sample) inside the (capped) surface, or on it.
  const PolyMesh closed = capped(mesh);
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const Vec3& p : mesh.positions) {
    lo = std::min(lo, p.minCoeff());
    hi = std::max(hi, p.maxCoeff());
  }
  const double onSurface = 2e-3 * (hi - lo);
  const size_t points = P.size() / 3, step = std::max<size_t>(1, points / 700);
  size_t tested = 0, outside = 0;
  for (size_t i = 0; i < points; i += step) {
    const Vec3 q(P[i * 3], P[i * 3 + 1], P[i * 3 + 2]);
    ++tested;
    if (windingNumber(closed, q) > 0.5) continue;
    if (meshdist::distanceToMesh(closed, q) < onSurface) continue;  // on the surface or an open end's cap
    ++outside;
  }
  EXPECT_LE(double(outside), 0.01 * double(tested)) << outside << " of " << tested << " points outside";

  // Coverage: ≥ 95 % of the true skeleton lies within one radius of a strand point.
  if (spec) {
    const std::vector<SkeletonPoint> bones = skeleton(*spec, e.skeletonExclude);
    size_t covered = 0;
    for (const SkeletonPoint& b : bones) {
      bool hit = false;
      for (size_t i = 0; i < points && !hit; i += 2)
        hit = (Vec3(P[i * 3], P[i * 3 + 1], P[i * 3 + 2]) - b.p).norm() <= b.radius;
      covered += hit ? 1 : 0;
    }
    EXPECT_GE(double(covered), 0.95 * double(bones.size())) << covered << " of " << bones.size();
  }
}

PolyMesh skin(const SkinSpec& s) { return tubegen::makeSkinTree(s); }

}  // namespace

TEST(Branching, OpenRootForkGroomsAsTrunkAndTwoArms) {
  const SkinSpec s = tubegen::skinFork(true);
  expectTreeOfStrands(skin(s), &s, {0.05, 0, 1});
  const Groomed g = groom(skin(s));
  const json& graph = g.stats["tubes"][0]["segments"];
  EXPECT_EQ(graph["root"], "open loop");
  ASSERT_EQ(graph["segments"].size(), 3u);
  EXPECT_EQ(graph["segments"][0]["children"].size(), 2u);
  // The branches' shares follow their cross-sections: the thicker arm (r 0.27 → 0.13) gets more.
  const json& a = graph["segments"][1];
  const json& b = graph["segments"][2];
  const double xa = a["end"][0], xb = b["end"][0];
  const int thick = int(xa > xb ? a["strands"] : b["strands"]), thin = int(xa > xb ? b["strands"] : a["strands"]);
  EXPECT_GT(thick, thin);
  EXPECT_LT(thick, 2 * thin);
}

TEST(Branching, ClosedForkRootsAtItsDominantTrunkEnd) {
  const SkinSpec s = tubegen::skinFork(false);
  expectTreeOfStrands(skin(s), &s, {0.05, 0, 1});
  const Groomed g = groom(skin(s));
  const json& graph = g.stats["tubes"][0]["segments"];
  EXPECT_EQ(graph["root"], "trunk end");
  // Every strand starts at the trunk's far end (z ≈ −0.36, the cap below the bone's start).
  const auto& P = g.buffers.positions;
  for (size_t s0 = 0; s0 + 1 < g.buffers.offsets.size(); s0 += 37) EXPECT_LT(P[g.buffers.offsets[s0] * 3 + 2], -0.2f);
  // Flipped, it roots at the hub instead: each arm and the trunk a lock of its own.
  const Groomed f = groom(skin(s), 600, true);
  EXPECT_EQ(f.stats["tubes"][0]["segments"]["root"], "hub");
  EXPECT_EQ(f.stats["tubes"][0]["strands"], 3 * 600);
}

TEST(Branching, CoarseJitteredForkGrooms) {
  SkinSpec s = tubegen::skinFork(true);
  s.cell = 0.13;
  s.jitter = 0.2;
  expectTreeOfStrands(skin(s), &s, {0.06, 0, 1});
}

TEST(Branching, StarRootsAtItsHubWithEverySpikeALock) {
  const SkinSpec s = tubegen::skinStar(5);
  // The hub (r 0.55) and the fillets where the spikes (r 0.24) leave it are the root region, not hair.
  expectTreeOfStrands(skin(s), &s, {0.05, 0.55 + 0.24, 5}, 300);
  const Groomed g = groom(skin(s), 300);
  const json& graph = g.stats["tubes"][0]["segments"];
  EXPECT_EQ(graph["root"], "hub");
  EXPECT_EQ(graph["segments"].size(), 5u);
  ASSERT_EQ(graph["junctions"].size(), 1u);
  EXPECT_EQ(graph["junctions"][0]["segment"], -1);
  EXPECT_EQ(graph["junctions"][0]["branches"].size(), 5u);
}

TEST(Branching, BinaryTreeSplitsTwiceAndConserves) {
  const SkinSpec s = tubegen::skinBinaryTree();
  expectTreeOfStrands(skin(s), &s, {0.05, 0, 1}, 800);
  const Groomed g = groom(skin(s), 800);
  const json& graph = g.stats["tubes"][0]["segments"];
  int tips = 0;
  for (const json& seg : graph["segments"]) tips += seg["children"].empty() ? 1 : 0;
  EXPECT_EQ(tips, 4);
  EXPECT_EQ(graph["junctions"].size(), 3u);
}

TEST(Branching, VesselWithThreeOpenEndsRootsAtTheWidestAndNeedsNoEigenSolve) {
  const SkinSpec s = tubegen::skinVessel();
  expectTreeOfStrands(skin(s), &s, {0.3, 0, 1});
  const Groomed g = groom(skin(s));
  const json& tube = g.stats["tubes"][0];
  EXPECT_EQ(tube["segments"]["root"], "open loop");
  // Three boundary loops are branching at once: no eigen solve for the field or the segmentation.
  EXPECT_EQ(g.stats["counters"]["eigenSolves"], 0);
  EXPECT_GT(double(tube["ms"]["segments"]), 0.0);
  // The root is the trunk's loop (z = 0.1): every strand starts there.
  const auto& P = g.buffers.positions;
  for (size_t k = 0; k + 1 < g.buffers.offsets.size(); k += 29) EXPECT_NEAR(P[g.buffers.offsets[k] * 3 + 2], 0.1, 0.12);
  // Flipped, it roots at the second widest loop, an arm's.
  const Groomed f = groom(skin(s), 600, true);
  const auto& Q = f.buffers.positions;
  EXPECT_GT(Q[f.buffers.offsets[0] * 3 + 2], 3.0f);
}

TEST(Branching, PantsFixtureGrooms) {
  expectTreeOfStrands(tubegen::makeBranching(24, 32), nullptr, {0.3, 0, 1});
}

TEST(Branching, PowerCellsHitTheirAreasAndPartitionTheNGon) {
  const int n = 24;
  const std::vector<Vec2> sites{{0.5, 0.1}, {-0.4, 0.3}, {-0.1, -0.5}};
  std::vector<Vec2> ngon;
  double area = 0;
  for (int j = 0; j < n; ++j) ngon.push_back(patternPoint(1.0, 2 * kPi * j / n, n));
  for (int j = 0; j < n; ++j) area += 0.5 * (ngon[j].x() * ngon[(j + 1) % n].y() - ngon[(j + 1) % n].x() * ngon[j].y());
  const std::vector<double> targets{0.5 * area, 0.3 * area, 0.2 * area};
  const auto cells = powerCells(sites, targets, n);
  ASSERT_EQ(cells.size(), 3u);
  double sum = 0;
  for (size_t i = 0; i < cells.size(); ++i) {
    double a = 0;
    for (size_t k = 0; k < cells[i].size(); ++k) {
      const Vec2& u = cells[i][k];
      const Vec2& v = cells[i][(k + 1) % cells[i].size()];
      a += 0.5 * (u.x() * v.y() - v.x() * u.y());
    }
    EXPECT_NEAR(a, targets[i], 1e-8 * area) << "cell " << i;
    sum += a;
  }
  EXPECT_NEAR(sum, area, 1e-12 * area);
}

// Robustness: irregular random forks, octopuses, closed forks with stubby arms and crowded spiky caps (seeded, so
// this is a fixed set): every piece of every one grooms, and every junction conserves strands.
TEST(Branching, RandomIrregularShapesAllGroom) {
  int shapes = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    for (int kind = 0; kind < 4; ++kind) {
      const PolyMesh m = skin(tubegen::randomSkin(kind, seed));
      const Groomed g = groom(m, 200);
      for (const json& t : g.stats["tubes"]) {
        ASSERT_EQ(t["status"], "ok") << "kind " << kind << " seed " << seed << ": " << t.dump().substr(0, 400);
        if (!t.contains("segments")) continue;
        const json& segs = t["segments"]["segments"];
        for (const json& s : segs) {
          if (s["children"].empty()) continue;
          int sum = 0;
          for (const json& c : s["children"]) sum += int(segs[size_t(c)]["strands"]);
          EXPECT_EQ(sum, int(s["strands"])) << "kind " << kind << " seed " << seed;
        }
      }
      ++shapes;
    }
  }
  EXPECT_EQ(shapes, 16);
}
