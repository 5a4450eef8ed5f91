// Repairs before the field (docs/method.md §1): small holes are filled with a warning; ends, tapered tips and branches
// are not holes; the repaired tubes groom, their strands inside the mesh, from the root ring to the tip.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hairtubes/pipeline.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/repair.h"
#include "hairtubes/segments.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

Tube onlyTube(const PolyMesh& m) {
  Result<CleanMesh> c = cleanMesh(m);
  EXPECT_TRUE(c.ok());
  std::vector<Tube> tubes = splitTubes(c.value);
  EXPECT_EQ(tubes.size(), 1u);
  return tubes.front();
}

// Every boundary loop closed by a fan from its centroid, the fan running against the loop's faces.
PolyMesh closedUp(PolyMesh m) {
  const Topology topo = analyzeTopology(m);
  for (const std::vector<uint32_t>& loop : topo.boundaryLoops) {
    bool along = false;
    for (size_t f = 0; f < m.faceCount() && !along; ++f)
      for (size_t i = 0; i < m.faceSize(f); ++i)
        if (m.face(f)[i] == loop[0] && m.face(f)[(i + 1) % m.faceSize(f)] == loop[1]) along = true;
    Vec3 c = Vec3::Zero();
    for (uint32_t v : loop) c += m.positions[v];
    const uint32_t centre = uint32_t(m.positions.size());
    m.positions.push_back(c / double(loop.size()));
    for (size_t i = 0; i < loop.size(); ++i) {
      const uint32_t a = loop[i], b = loop[(i + 1) % loop.size()];
      m.addFace(along ? std::vector<uint32_t>{b, a, centre} : std::vector<uint32_t>{a, b, centre});
    }
  }
  return m;
}

// The surface as the core sees it (isolines.h): a triangle as it is, a polygon as a fan around its vertex average.
template <class Fn>
void forEachTriangle(const PolyMesh& m, Fn fn) {
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const size_t n = m.faceSize(f);
    if (n == 3) {
      fn(m.positions[v[0]], m.positions[v[1]], m.positions[v[2]]);
      continue;
    }
    const Vec3 c = faceCenter(m, f);
    for (size_t i = 0; i < n; ++i) fn(c, m.positions[v[i]], m.positions[v[(i + 1) % n]]);
  }
}

// Generalized winding number of q for a closed mesh: ±1 inside, 0 outside.
double winding(const PolyMesh& m, const Vec3& q) {
  double sum = 0;
  forEachTriangle(m, [&](const Vec3& pa, const Vec3& pb, const Vec3& pc) {
    const Vec3 a = pa - q, b = pb - q, c = pc - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    sum += 2 * std::atan2(a.dot(b.cross(c)), la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  });
  return sum / (4 * kPi);
}

// Distance from q to triangle abc (closest point by Voronoi region of the triangle).
double triangleDistance(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = q - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = q - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (q - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = q - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (q - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return (q - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1 / (va + vb + vc);
  return (q - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double surfaceDistance(const PolyMesh& m, const Vec3& q) {
  double best = std::numeric_limits<double>::infinity();
  forEachTriangle(m, [&](const Vec3& a, const Vec3& b, const Vec3& c) { best = std::min(best, triangleDistance(q, a, b, c)); });
  return best;
}

json stats(const Pipeline& p) { return json::parse(p.statsJson()); }

bool hasWarning(const json& tube, const std::string& what) {
  for (const json& w : tube["warnings"])
    if (w.get<std::string>().find(what) != std::string::npos) return true;
  return false;
}

struct RingShape {
  Vec3 centre = Vec3::Zero(), normal = Vec3::Zero();
  double radius = 0;
};

RingShape ringShape(const DebugLayers& d, size_t ring) {
  RingShape s;
  const uint32_t a = d.ringOffsets[ring], b = d.ringOffsets[ring + 1];
  auto point = [&](uint32_t i) { return Vec3(d.ringPoints[3 * i], d.ringPoints[3 * i + 1], d.ringPoints[3 * i + 2]); };
  for (uint32_t i = a; i < b; ++i) s.centre += point(i);
  s.centre /= double(b - a);
  for (uint32_t i = a; i < b; ++i) {
    s.radius = std::max(s.radius, (point(i) - s.centre).norm());
    s.normal += (point(i) - s.centre).cross(point(i + 1 < b ? i + 1 : a) - s.centre);
  }
  if (s.normal.norm() > 0) s.normal.normalize();
  return s;
}

// Within the ring's disc: off its plane and beyond its radius by at most tol.
bool onRingDisc(const RingShape& r, const Vec3& p, double tol) {
  const Vec3 d = p - r.centre;
  const double off = std::abs(d.dot(r.normal));
  return off <= tol && (d - off * r.normal).norm() <= r.radius + tol;
}

GroomParams params() {
  GroomParams p;
  p.strands.hairsPerTube = 200;
  p.rings.isolines = 24;
  p.rings.pointsPerRing = 16;
  return p;
}

}  // namespace

TEST(HoleFill, AMissingSideTriangleIsFilled) {
  Tube t = onlyTube(tubegen::makeHoledTube(1, false));
  Topology topo = analyzeTopology(t.mesh);
  ASSERT_EQ(topo.boundaryLoops.size(), 3u);
  const size_t vertices = t.mesh.vertexCount(), faces = t.mesh.faceCount();
  const std::vector<std::string> w = fillSmallHoles(t, topo);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].rfind("filled a hole of 3 edges (perimeter ", 0), 0u) << w[0];
  EXPECT_NE(w[0].find("% of the cross-section there)"), std::string::npos) << w[0];
  EXPECT_EQ(t.mesh.vertexCount(), vertices + 1);  // the centroid, after the tube's own vertices
  EXPECT_EQ(t.mesh.faceCount(), faces + 3);
  EXPECT_EQ(t.cleanVertex.size(), vertices);
  EXPECT_EQ(topo.boundaryLoops.size(), 2u);
  EXPECT_TRUE(topo.manifold());
  EXPECT_EQ(topo.inconsistentOrientation, 0u);  // the fan runs with its neighbours
  EXPECT_EQ(topo.genus, 0);
  // The two loops left are the tube's ends, 16 edges each.
  EXPECT_EQ(topo.boundaryLoops[0].size(), 16u);
  EXPECT_EQ(topo.boundaryLoops[1].size(), 16u);
}

TEST(HoleFill, ATornCapIsFilled) {
  Tube t = onlyTube(tubegen::makeTornCap(3, false));
  Topology topo = analyzeTopology(t.mesh);
  ASSERT_EQ(topo.boundaryLoops.size(), 2u);  // the root and the tear
  const std::vector<std::string> w = fillSmallHoles(t, topo);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].rfind("filled a hole of ", 0), 0u) << w[0];
  ASSERT_EQ(topo.boundaryLoops.size(), 1u);
  EXPECT_EQ(topo.boundaryLoops[0].size(), 16u);  // only the root is left open
  EXPECT_EQ(topo.inconsistentOrientation, 0u);
}

TEST(HoleFill, EndsTaperedTipsAndBranchesAreNotHoles) {
  tubegen::TubeSpec spiky;  // an open tip a sixth of the root: still an end (nothing lies past it)
  spiky.around = 12;
  spiky.along = 30;
  spiky.tipRadius = 0.05;
  spiky.bend = 1.0;
  tubegen::TubeSpec capped = spiky;
  capped.tipCap = tubegen::Cap::Fan;
  for (const PolyMesh& m : {tubegen::makeTube(spiky), tubegen::makeTube(capped), tubegen::makeBranching(12, 30),
                            tubegen::makeCylinder(1.0, 4.0, 24, 48)}) {
    Tube t = onlyTube(m);
    Topology topo = analyzeTopology(t.mesh);
    const size_t loops = topo.boundaryLoops.size(), vertices = t.mesh.vertexCount();
    EXPECT_TRUE(fillSmallHoles(t, topo).empty());
    EXPECT_EQ(topo.boundaryLoops.size(), loops);
    EXPECT_EQ(t.mesh.vertexCount(), vertices);
  }
}

TEST(HoleFill, ALargeGashStaysABranch) {
  // 40 faces out of the side: the loop is longer than half the ring rootward of it, so it is not a hole.
  Tube t = onlyTube(tubegen::makeHoledTube(40, false));
  Topology topo = analyzeTopology(t.mesh);
  ASSERT_EQ(topo.boundaryLoops.size(), 3u);
  EXPECT_TRUE(fillSmallHoles(t, topo).empty());
  EXPECT_EQ(topo.boundaryLoops.size(), 3u);
}

TEST(HoleFill, FilledTubesGroomInsideFromRootRingToTip) {
  struct Case {
    const char* name;
    PolyMesh mesh;
    const char* tubeClass;
  };
  const std::vector<Case> cases = {{"holed tube", tubegen::makeHoledTube(1, false), "open-both"},
                                   {"holed tube, irregular", tubegen::makeHoledTube(2, true), "open-both"},
                                   {"torn cap", tubegen::makeTornCap(3, false), "closed-tip"},
                                   {"torn cap, irregular", tubegen::makeTornCap(3, true), "closed-tip"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(c.mesh).ok());
    ASSERT_TRUE(p.setParams(params()).ok());
    ASSERT_TRUE(p.run().ok());
    const json s = stats(p);
    ASSERT_EQ(s["tubes"].size(), 1u);
    const json& tube = s["tubes"][0];
    ASSERT_EQ(tube["status"], "ok") << tube.dump();
    EXPECT_EQ(tube["class"], c.tubeClass);
    EXPECT_TRUE(hasWarning(tube, "filled a hole of ")) << tube["warnings"].dump();
    const json report = json::parse(p.reportJson());
    EXPECT_TRUE(hasWarning(report["tubes"][0], "filled a hole of "));
    ASSERT_EQ(tube["strands"], 200);

    const PolyMesh closed = closedUp(c.mesh);
    const StrandBuffers& b = p.buffers();
    const DebugLayers& d = p.debug();
    const size_t rings = d.ringOffsets.size() - 1;
    ASSERT_EQ(rings, 24u);
    const RingShape root = ringShape(d, 0), tip = ringShape(d, rings - 1);
    size_t points = 0, inside = 0, rooted = 0, tipped = 0, near = 0;
    double worst = 0;
    for (size_t i = 0; i + 1 < b.offsets.size(); ++i) {
      for (uint32_t k = b.offsets[i] + 1; k + 1 < b.offsets[i + 1]; ++k) {  // the ends lie on the end discs
        const Vec3 q(b.positions[3 * k], b.positions[3 * k + 1], b.positions[3 * k + 2]);
        ++points;
        // Inside, or on the surface (the outer strands lie on it, §6), up to float rounding.
        if (std::abs(winding(closed, q)) > 0.5) {
          ++inside;
          continue;
        }
        const double off = surfaceDistance(c.mesh, q);
        inside += off < 1e-5 ? 1 : 0;
        worst = std::max(worst, off);
        near += off < 1e-3 ? 1 : 0;
      }
      auto at = [&](uint32_t k) { return Vec3(b.positions[3 * k], b.positions[3 * k + 1], b.positions[3 * k + 2]); };
      rooted += onRingDisc(root, at(b.offsets[i]), 0.02) ? 1 : 0;
      tipped += onRingDisc(tip, at(b.offsets[i + 1] - 1), 0.02) ? 1 : 0;
    }
    EXPECT_GE(double(inside), 0.99 * double(points)) << inside << " of " << points << "; outside by up to " << worst << ", " << near << " by < 1e-3";
    EXPECT_EQ(rooted, 200u);
    EXPECT_EQ(tipped, 200u);
  }
}

TEST(HoleFill, TheIrregularTornCapIsFilledUpToHalfTheRing) {
  // Mixed faces: 3 faces missing leave a loop of 8 edges, 4 faces one of 10 edges past half the ring there.
  for (size_t missing : {3u, 4u}) {
    Tube t = onlyTube(tubegen::makeTornCap(missing, true));
    Topology topo = analyzeTopology(t.mesh);
    ASSERT_EQ(topo.boundaryLoops.size(), 2u);
    EXPECT_EQ(topo.boundaryLoops[1].size(), missing == 3 ? 8u : 10u);
    EXPECT_EQ(fillSmallHoles(t, topo).size(), missing == 3 ? 1u : 0u);
  }
}

// A fork with a hole in its trunk: the hole is filled before the field, and its centre vertex and fan lie past the
// tube's map to the clean mesh. The segments' pieces map each of their vertices and faces to a clean one, or to
// kNoClean for the filled hole's (the pipeline fuzzer found a read past the tube's map there).
TEST(HoleFill, AFilledHoleInABranchingPieceHasNoCleanVertexOrFace) {
  const PolyMesh fork = tubegen::makeBranching(16, 30);
  const PolyMesh holed = tubegen::withoutFaces(fork, tubegen::facesNearest(fork, Vec3(0.3, 0.0, -1.0), 1));
  Result<CleanMesh> clean = cleanMesh(holed);
  ASSERT_TRUE(clean.ok());
  std::vector<Tube> tubes = splitTubes(clean.value);
  ASSERT_EQ(tubes.size(), 1u);
  Tube t = tubes.front();
  Topology topo = analyzeTopology(t.mesh);
  ASSERT_EQ(topo.boundaryLoops.size(), 4u);  // the trunk's root, the two arms' tips and the hole
  ASSERT_EQ(fillSmallHoles(t, topo).size(), 1u);
  ASSERT_LT(t.cleanVertex.size(), t.mesh.vertexCount());
  ASSERT_LT(t.cleanFace.size(), t.mesh.faceCount());
  const Result<SegmentTree> tree = segmentTube(t, topo, buildOperators(t.mesh), FieldParams{}, Vec3::Zero(), false);
  ASSERT_TRUE(tree.ok()) << tree.status.message;
  ASSERT_EQ(tree.value.segments.size(), 3u);
  size_t noVertex = 0, noFace = 0;
  for (const TubeSegment& seg : tree.value.segments) {
    ASSERT_EQ(seg.piece.cleanVertex.size(), seg.piece.mesh.vertexCount());
    ASSERT_EQ(seg.piece.cleanFace.size(), seg.piece.mesh.faceCount());
    for (uint32_t c : seg.piece.cleanVertex) {
      EXPECT_TRUE(c == kNoClean || c < clean.value.mesh.vertexCount()) << c;
      noVertex += c == kNoClean;
    }
    for (uint32_t c : seg.piece.cleanFace) {
      EXPECT_TRUE(c == kNoClean || c < clean.value.mesh.faceCount()) << c;
      noFace += c == kNoClean;
    }
  }
  EXPECT_EQ(noVertex, 1u);  // the hole's centre, in the trunk's piece
  EXPECT_GE(noFace, 4u);    // its fan (a quad's hole: four triangles, more where a junction level cuts them)
}
