// Half-edge topology (docs/method.md §1 validation, §5 boundary loops): loops, Euler characteristic, genus,
// non-manifold edges and vertices, orientation, face adjacency, tube reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "hairtubes/mesh.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

PolyMesh cube() {
  PolyMesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  for (auto f : std::vector<std::vector<uint32_t>>{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}})
    m.addFace(f);
  return m;
}

// Every consecutive pair (a, b) of a loop is a directed edge of some face: the loop follows the faces.
bool followsFaces(const PolyMesh& m, const std::vector<uint32_t>& loop) {
  std::set<std::pair<uint32_t, uint32_t>> directed;
  for (size_t f = 0; f < m.faceCount(); ++f)
    for (size_t i = 0; i < m.faceSize(f); ++i) directed.emplace(m.face(f)[i], m.face(f)[(i + 1) % m.faceSize(f)]);
  for (size_t i = 0; i < loop.size(); ++i)
    if (!directed.count({loop[i], loop[(i + 1) % loop.size()]})) return false;
  return true;
}

}  // namespace

TEST(Topology, OpenCylinder) {
  for (bool triangles : {false, true}) {
    const int around = 12, along = 6;
    const PolyMesh m = tubegen::makeCylinder(1.0, 2.0, around, along, triangles);
    const Topology t = analyzeTopology(m);
    ASSERT_EQ(t.boundaryLoops.size(), 2u);
    for (const auto& loop : t.boundaryLoops) {
      EXPECT_EQ(loop.size(), size_t(around));
      EXPECT_EQ(loop[0], *std::min_element(loop.begin(), loop.end()));  // starts at its lowest vertex
      EXPECT_TRUE(followsFaces(m, loop));
      EXPECT_EQ(std::set<uint32_t>(loop.begin(), loop.end()).size(), loop.size());
    }
    EXPECT_LT(t.boundaryLoops[0][0], t.boundaryLoops[1][0]);
    EXPECT_EQ(t.euler, 0);
    EXPECT_EQ(t.genus, 0);
    EXPECT_TRUE(t.manifold());
    EXPECT_EQ(t.inconsistentOrientation, 0u);
    EXPECT_EQ(int(t.edges), int(m.vertexCount()) + int(m.faceCount()));
  }
}

TEST(Topology, ClosedCubeAndCappedTube) {
  const Topology t = analyzeTopology(cube());
  EXPECT_EQ(t.edges, 12u);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.genus, 0);
  EXPECT_TRUE(t.boundaryLoops.empty());
  EXPECT_EQ(t.inconsistentOrientation, 0u);

  tubegen::TubeSpec spec;
  spec.around = 10;
  spec.along = 8;
  spec.rootCap = tubegen::Cap::NGon;
  spec.tipCap = tubegen::Cap::Fan;
  const Topology capped = analyzeTopology(tubegen::makeTube(spec));
  EXPECT_EQ(capped.euler, 2);
  EXPECT_EQ(capped.genus, 0);
  EXPECT_TRUE(capped.boundaryLoops.empty());
  EXPECT_TRUE(capped.manifold());
  EXPECT_EQ(capped.inconsistentOrientation, 0u);
}

TEST(Topology, DiscHasOneLoop) {
  const PolyMesh grid = tubegen::makeGrid(3, 3);
  const Topology t = analyzeTopology(grid);
  ASSERT_EQ(t.boundaryLoops.size(), 1u);
  // Grid vertices j*4+i; the boundary walked counter-clockwise (the faces' direction) from vertex 0.
  EXPECT_EQ(t.boundaryLoops[0], (std::vector<uint32_t>{0, 1, 2, 3, 7, 11, 15, 14, 13, 12, 8, 4}));
  EXPECT_EQ(t.euler, 1);
  EXPECT_EQ(t.genus, 0);
  const Topology card = analyzeTopology(tubegen::makeCard(0.2, 1.0, 3, 10, 0.5));
  EXPECT_EQ(card.boundaryLoops.size(), 1u);
  EXPECT_EQ(card.boundaryLoops[0].size(), size_t(2 * (3 + 10)));
}

TEST(Topology, TorusHasGenusOne) {
  const Topology t = analyzeTopology(tubegen::makeTorus(2.0, 0.5, 8, 12));
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.genus, 1);
  EXPECT_TRUE(t.boundaryLoops.empty());
  EXPECT_TRUE(t.manifold());
}

TEST(Topology, BranchingIsAPairOfPants) {
  const Topology t = analyzeTopology(tubegen::makeBranching(12, 8));
  EXPECT_EQ(t.boundaryLoops.size(), 3u);
  EXPECT_EQ(t.euler, -1);
  EXPECT_EQ(t.genus, 0);
}

TEST(Topology, NonManifoldEdgeCounted) {
  const PolyMesh m = tubegen::makeNonManifold();
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.nonManifoldEdges, 1u);
  EXPECT_FALSE(t.manifold());
  EXPECT_EQ(t.genus, -1);
  Tube tube;
  tube.mesh = m;
  const TubeReport r = validateTube(tube, t);
  EXPECT_EQ(r.nonManifoldEdges, 1u);
  EXPECT_EQ(r.faceSizes, (std::map<int, size_t>{{4, 3}}));
  EXPECT_NE(std::find(r.warnings.begin(), r.warnings.end(), "1 non-manifold edge"), r.warnings.end());
}

TEST(Topology, PinchedVertexIsNonManifold) {
  // Two triangles touching at vertex 2 only (a bowtie): two boundary cycles through one vertex.
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0, 2, 0), Vec3(1, 2, 0)};
  m.addFace({0, 1, 2});
  m.addFace({2, 4, 3});
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.nonManifoldVertices, 1u);
  EXPECT_EQ(t.nonManifoldEdges, 0u);
  EXPECT_EQ(t.boundaryLoops, (std::vector<std::vector<uint32_t>>{{0, 1, 2}, {2, 4, 3}}));
  EXPECT_EQ(t.genus, -1);
  Tube tube;
  tube.mesh = m;
  const TubeReport r = validateTube(tube, t);
  EXPECT_EQ(r.boundaryLoopSizes, (std::vector<size_t>{3, 3}));
  EXPECT_NE(std::find(r.warnings.begin(), r.warnings.end(), "1 non-manifold vertex"), r.warnings.end());
}

TEST(Topology, OrientationFlipDetected) {
  PolyMesh m = cube();
  std::reverse(m.faceVerts.begin() + m.faceStart[2], m.faceVerts.begin() + m.faceStart[3]);
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.inconsistentOrientation, 4u);
  EXPECT_EQ(t.euler, 2);
  EXPECT_TRUE(t.manifold());

  tubegen::TubeSpec spec;
  spec.around = 8;
  spec.along = 4;
  spec.flipWinding = true;  // every face reversed: still consistent
  const Topology flipped = analyzeTopology(tubegen::makeTube(spec));
  EXPECT_EQ(flipped.inconsistentOrientation, 0u);
  ASSERT_EQ(flipped.boundaryLoops.size(), 2u);
  EXPECT_EQ(flipped.boundaryLoops[0].size(), 8u);
}

TEST(Topology, LoopsFollowFlippedFaces) {
  PolyMesh grid = tubegen::makeGrid(2, 1);
  for (size_t f = 0; f < grid.faceCount(); ++f)
    std::reverse(grid.faceVerts.begin() + grid.faceStart[f], grid.faceVerts.begin() + grid.faceStart[f + 1]);
  const Topology t = analyzeTopology(grid);
  ASSERT_EQ(t.boundaryLoops.size(), 1u);
  EXPECT_EQ(t.boundaryLoops[0], (std::vector<uint32_t>{0, 3, 4, 5, 2, 1}));  // clockwise now
}

TEST(FaceAdjacency, GridNeighbours) {
  const PolyMesh grid = tubegen::makeGrid(3, 2);  // faces j*3+i
  const FaceAdjacency adj = faceAdjacency(grid);
  ASSERT_EQ(adj.start.size(), 7u);
  auto of = [&](size_t f) {
    return std::vector<uint32_t>(adj.neighbours.begin() + adj.start[f], adj.neighbours.begin() + adj.start[f + 1]);
  };
  EXPECT_EQ(of(0), (std::vector<uint32_t>{1, 3}));
  EXPECT_EQ(of(4), (std::vector<uint32_t>{1, 3, 5}));
  EXPECT_EQ(of(5), (std::vector<uint32_t>{2, 4}));
  const FaceAdjacency fins = faceAdjacency(tubegen::makeNonManifold());
  EXPECT_EQ(fins.neighbours.size(), 6u);  // three fins on one edge: each sees the other two
}

TEST(ValidateTube, ReportOfACleanTube) {
  tubegen::TubeSpec spec;
  spec.around = 6;
  spec.along = 5;
  spec.faces = tubegen::Faces::Mixed;
  Result<CleanMesh> clean = cleanMesh(tubegen::makeTube(spec));
  ASSERT_TRUE(clean.ok()) << clean.status.message;
  const std::vector<Tube> tubes = splitTubes(clean.value);
  ASSERT_EQ(tubes.size(), 1u);
  const TubeReport r = validateTube(tubes[0], analyzeTopology(tubes[0].mesh));
  EXPECT_EQ(r.vertices, 30u);
  EXPECT_EQ(r.faces, size_t(r.faceSizes.count(3) ? r.faceSizes.at(3) : 0) +
                         size_t(r.faceSizes.count(4) ? r.faceSizes.at(4) : 0));
  EXPECT_EQ(r.boundaryLoopSizes, (std::vector<size_t>{6, 6}));
  EXPECT_EQ(r.euler, 0);
  EXPECT_EQ(r.genus, 0);
  EXPECT_FALSE(r.nonFinite);
  EXPECT_TRUE(r.warnings.empty());
}

// --- orientability (the adversarial corpus's Möbius strip and Klein bottle) -----------------------------------------

TEST(Topology, AMoebiusStripAndAKleinBottleAreNotOrientable) {
  const Topology moebius = analyzeTopology(tubegen::makeBand(48, 4, true));
  EXPECT_FALSE(moebius.orientable);
  EXPECT_TRUE(moebius.manifold());
  EXPECT_EQ(moebius.boundaryLoops.size(), 1u);  // one boundary, twice as long as the band
  // Euler characteristic 0 and genus 1 by the formula, like a torus: only the windings tell them apart.
  const Topology klein = analyzeTopology(tubegen::makeKleinBottle());
  EXPECT_EQ(klein.euler, 0);
  EXPECT_FALSE(klein.orientable);
}

TEST(Topology, OrientableSurfacesStaySoWhateverTheirWinding) {
  EXPECT_TRUE(analyzeTopology(tubegen::makeBand(48, 4, false)).orientable);
  EXPECT_TRUE(analyzeTopology(tubegen::makeTorus(1.0, 0.3, 24, 12)).orientable);
  // Every other face of a cylinder wound backwards: inconsistent, but a flip of those faces mends it.
  PolyMesh cylinder = tubegen::makeCylinder(0.5, 3.0, 16, 20);
  PolyMesh mixed;
  mixed.positions = cylinder.positions;
  for (size_t f = 0; f < cylinder.faceCount(); ++f) {
    std::vector<uint32_t> c(cylinder.face(f), cylinder.face(f) + cylinder.faceSize(f));
    if (f % 2) std::reverse(c.begin(), c.end());
    mixed.addFace(c);
  }
  const Topology t = analyzeTopology(mixed);
  EXPECT_GT(t.inconsistentOrientation, 0u);
  EXPECT_TRUE(t.orientable);
}

TEST(Topology, ANonOrientableTubeIsRefusedAsSuchAndTheOthersGroom) {
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(tubegen::merge({tubegen::makeBand(48, 4, true), tubegen::makeCylinder(0.3, 3.0, 12, 24)})).ok());
  GroomParams params;
  params.strands.hairsPerTube = 50;
  ASSERT_TRUE(p.setParams(params).ok());
  p.run();
  const std::string stats = p.statsJson();
  EXPECT_NE(stats.find("\"status\":\"unsupported-topology\""), std::string::npos) << stats;
  EXPECT_NE(stats.find("tube 0: not an orientable surface (a Möbius strip or a Klein bottle)"), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"groomed\":1"), std::string::npos) << stats;
}

namespace {

// analyzeTopology by brute force, for comparison: edges in a std::map, a vertex's fans by joining its corners
// pairwise (two corners at v are in one fan when they share a neighbour w, directly or through others), and the
// boundary walk of topology.cpp's rule with std::map incidence lists.
Topology referenceTopology(const PolyMesh& m) {
  Topology t;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, uint32_t>>> edges;  // → (from, face)
  for (uint32_t f = 0; f < m.faceCount(); ++f)
    for (size_t i = 0; i < m.faceSize(f); ++i) {
      const uint32_t a = m.face(f)[i], b = m.face(f)[(i + 1) % m.faceSize(f)];
      edges[{std::min(a, b), std::max(a, b)}].push_back({a, f});
    }
  t.edges = edges.size();
  for (auto& [key, uses] : edges) {
    std::sort(uses.begin(), uses.end(), [](auto x, auto y) { return std::tie(x.second, x.first) < std::tie(y.second, y.first); });
    if (uses.size() > 2) ++t.nonManifoldEdges;
    if (uses.size() == 2 && uses[0].first == uses[1].first) ++t.inconsistentOrientation;
  }
  // Fans: corners of v, each with its two neighbours; join corners sharing a neighbour until nothing changes.
  std::map<uint32_t, std::vector<std::pair<uint32_t, uint32_t>>> around;  // v → (prev, next) per corner
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const size_t n = m.faceSize(f);
    for (size_t i = 0; i < n; ++i)
      around[m.face(f)[i]].push_back({m.face(f)[(i + n - 1) % n], m.face(f)[(i + 1) % n]});
  }
  for (const auto& [v, corners] : around) {
    std::vector<size_t> fan(corners.size());
    std::iota(fan.begin(), fan.end(), size_t(0));
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t a = 0; a < corners.size(); ++a)
        for (size_t b = 0; b < corners.size(); ++b) {
          const auto [pa, na] = corners[a];
          const auto [pb, nb] = corners[b];
          const bool share = pa == pb || pa == nb || na == pb || na == nb;
          if (share && fan[a] != fan[b]) fan[a] = fan[b] = std::min(fan[a], fan[b]), changed = true;
        }
    }
    if (std::set<size_t>(fan.begin(), fan.end()).size() > 1) ++t.nonManifoldVertices;
  }
  // Boundary: edges of one face (not from a vertex to itself), numbered in edge order; per vertex its outgoing
  // then incoming edges, each by the other end, then number.
  std::vector<std::pair<uint32_t, uint32_t>> boundary;
  for (const auto& [key, uses] : edges)
    if (uses.size() == 1 && key.first != key.second)
      boundary.push_back({uses[0].first, uses[0].first == key.first ? key.second : key.first});
  std::map<uint32_t, std::set<std::tuple<bool, uint32_t, uint32_t>>> inc;
  for (uint32_t e = 0; e < boundary.size(); ++e) {
    inc[boundary[e].first].insert({false, boundary[e].second, e});
    inc[boundary[e].second].insert({true, boundary[e].first, e});
  }
  std::vector<bool> used(boundary.size(), false);
  auto nextEdge = [&](uint32_t v, uint32_t& other) {
    for (const auto& [incoming, w, e] : inc[v])
      if (!used[e]) return used[e] = true, other = w, true;
    return false;
  };
  for (const auto& entry : std::map<uint32_t, std::set<std::tuple<bool, uint32_t, uint32_t>>>(inc)) {
    const uint32_t v = entry.first;
    uint32_t next = 0;
    while (nextEdge(v, next)) {
      std::vector<uint32_t> path{v};
      while (true) {
        const auto at = std::find(path.begin(), path.end(), next);
        if (at != path.end()) {
          std::vector<uint32_t> loop(at, path.end());
          std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
          t.boundaryLoops.push_back(loop);
          path.erase(at + 1, path.end());
          if (path.size() == 1) break;
        } else {
          path.push_back(next);
        }
        if (!nextEdge(path.back(), next)) {
          t.boundaryLoops.push_back(path);
          break;
        }
      }
    }
  }
  std::sort(t.boundaryLoops.begin(), t.boundaryLoops.end());
  return t;
}

void expectSameTopology(const PolyMesh& m, const std::string& what) {
  const Topology got = analyzeTopology(m), want = referenceTopology(m);
  EXPECT_EQ(got.edges, want.edges) << what;
  EXPECT_EQ(got.nonManifoldEdges, want.nonManifoldEdges) << what;
  EXPECT_EQ(got.nonManifoldVertices, want.nonManifoldVertices) << what;
  EXPECT_EQ(got.inconsistentOrientation, want.inconsistentOrientation) << what;
  EXPECT_EQ(got.boundaryLoops, want.boundaryLoops) << what;
}

}  // namespace

// The flat half-edge pass (counting sort, runs per edge, one CSR for the boundary) against the brute force above,
// on meshes that hit every case: random faces over few vertices (non-manifold edges, pinched and repeated
// vertices, faces run both ways, edges from a vertex to itself), tubes with holes, a pinch, and a fork.
TEST(Topology, MatchesABruteForceReferenceOnRandomAndIrregularMeshes) {
  std::mt19937 rng(11);
  int nonManifold = 0, pinched = 0, inconsistent = 0, multiLoop = 0;
  for (int trial = 0; trial < 300; ++trial) {
    PolyMesh m;
    const uint32_t nv = 4 + rng() % 20;
    for (uint32_t v = 0; v < nv; ++v) m.positions.emplace_back(double(v), double(v * v % 7), 0.0);
    const int faces = 1 + int(rng() % 30);
    for (int f = 0; f < faces; ++f) {
      std::vector<uint32_t> face(3 + rng() % 3);
      for (uint32_t& v : face) v = rng() % nv;
      if (trial % 3 == 0) {  // mostly distinct corners, as cleaning leaves them
        std::sort(face.begin(), face.end());
        face.erase(std::unique(face.begin(), face.end()), face.end());
        if (face.size() < 3) continue;
        std::shuffle(face.begin(), face.end(), rng);
      }
      m.addFace(face);
    }
    if (m.faceCount() == 0) continue;
    expectSameTopology(m, "random mesh " + std::to_string(trial));
    const Topology t = referenceTopology(m);
    nonManifold += t.nonManifoldEdges > 0, pinched += t.nonManifoldVertices > 0;
    inconsistent += t.inconsistentOrientation > 0, multiLoop += t.boundaryLoops.size() > 1;
  }
  // The random meshes did reach each case.
  EXPECT_GT(nonManifold, 50);
  EXPECT_GT(pinched, 50);
  EXPECT_GT(inconsistent, 50);
  EXPECT_GT(multiLoop, 50);
  expectSameTopology(tubegen::makeHoledTube(1, false), "holed tube");
  expectSameTopology(tubegen::makeHoledTube(2, true), "holed tube, irregular");
  expectSameTopology(tubegen::makeBranching(12, 30), "fork");
  expectSameTopology(cube(), "cube");
}
