// Half-edge topology (docs/method.md §1 validation, §5 boundary loops): loops, Euler characteristic, genus,
// non-manifold edges and vertices, orientation, face adjacency, tube reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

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
