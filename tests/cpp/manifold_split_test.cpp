// Non-manifold pieces split into manifold ones (manifold_split.h, docs/method.md §1): T joints, crossed cards,
// fans on one edge, pinched tubes and double-sided cards, regular and irregular. Every piece is manifold, faces
// are conserved (less dropped duplicates), crossing cards stay whole, manifold tubes and their ids are untouched,
// and every piece grooms with its strands on its own surface.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hairtubes/manifold_split.h"
#include "hairtubes/mesh.h"
#include "hairtubes/pipeline.h"
#include "mesh_distance.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

tubegen::CardSpec plainCard() {
  tubegen::CardSpec s;
  s.width = 0.6;
  s.length = 3.0;
  s.across = 6;
  s.along = 24;
  return s;
}

struct Case {
  std::string name;
  PolyMesh mesh;
  std::vector<size_t> pieceFaces;  // faces of each piece, in piece order
  size_t duplicates = 0;
  bool card = true;                // else tubes along z (the pinched pair)
  bool irregular = false;
};

std::vector<Case> cases() {
  const tubegen::CardSpec plain = plainCard(), rough = tubegen::irregularNonManifoldCard();
  const size_t plainFaces = tubegen::makeShapedCard(plain).faceCount();  // 144 quads
  const size_t roughFaces = tubegen::makeShapedCard(rough).faceCount();  // 288 triangles
  const size_t pinched = tubegen::makePinchedTubes(false).faceCount() / 2;
  const size_t pinchedRough = tubegen::makePinchedTubes(true).faceCount() / 2;
  return {
      // A T joint: the card stays whole (its halves continue each other flatly), the half card is cut loose.
      {"T joint", tubegen::makeCrossedCards(plain, kHalfPi, true), {plainFaces, plainFaces / 2}},
      {"T joint, irregular", tubegen::makeCrossedCards(rough, 1.1, true), {roughFaces, roughFaces / 2}, 0, true, true},
      // Crossed cards: two whole cards, not four halves.
      {"crossed", tubegen::makeCrossedCards(plain, kHalfPi, false), {plainFaces, plainFaces}},
      {"crossed, irregular", tubegen::makeCrossedCards(rough, 1.1, false), {roughFaces, roughFaces}, 0, true, true},
      {"double-sided", tubegen::makeDoubleSidedCard(plain), {plainFaces}, plainFaces},
      {"double-sided, irregular", tubegen::makeDoubleSidedCard(rough), {roughFaces}, roughFaces, true, true},
      // Five triangles at 72°, alternating: the two 144° opposite pairs (0, 3) and (1, 4), and triangle 2 alone.
      {"edge fan", tubegen::makeEdgeFan(5, false), {2, 2, 1}},
      {"edge fan, irregular", tubegen::makeEdgeFan(6, true), {2, 2, 2}, 0, true, true},
      {"pinched tubes", tubegen::makePinchedTubes(false), {pinched, pinched}, 0, false},
      {"pinched tubes, irregular", tubegen::makePinchedTubes(true), {pinchedRough, pinchedRough}, 0, false, true},
  };
}

CleanMesh cleaned(const PolyMesh& m) {
  Result<CleanMesh> c = cleanMesh(m);
  EXPECT_TRUE(c.ok()) << c.status.message;
  return std::move(c.value);
}

void expectSameTube(const Tube& a, const Tube& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.faceStart, b.mesh.faceStart);
  EXPECT_EQ(a.mesh.faceVerts, b.mesh.faceVerts);
  EXPECT_EQ(a.mesh.cornerUV, b.mesh.cornerUV);
  EXPECT_EQ(a.cleanVertex, b.cleanVertex);
  EXPECT_EQ(a.cleanFace, b.cleanFace);
  EXPECT_EQ(a.warnings, b.warnings);
}

GroomParams params() {
  GroomParams p;
  p.strands.hairsPerTube = 100;
  p.rings.isolines = 12;
  p.rings.pointsPerRing = 12;
  return p;
}

}  // namespace

TEST(ManifoldSplit, EveryPieceIsManifoldAndEveryFaceIsKeptOnce) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const CleanMesh clean = cleaned(c.mesh);
    const std::vector<Tube> tubes = splitTubes(clean);
    ASSERT_EQ(tubes.size(), 1u);
    EXPECT_FALSE(analyzeTopology(tubes[0].mesh).manifold());
    const ManifoldSplit s = splitNonManifold(tubes[0]);
    EXPECT_EQ(s.duplicateFaces, c.duplicates);
    std::vector<size_t> faces;
    std::vector<uint32_t> cleanFaces;
    for (const Tube& piece : s.pieces) {
      const Topology t = analyzeTopology(piece.mesh);
      EXPECT_EQ(t.nonManifoldEdges, 0u);
      EXPECT_EQ(t.nonManifoldVertices, 0u);
      EXPECT_EQ(t.inconsistentOrientation, 0u);
      faces.push_back(piece.mesh.faceCount());
      cleanFaces.insert(cleanFaces.end(), piece.cleanFace.begin(), piece.cleanFace.end());
      // Copies sit where their clean vertex is, and faces keep their corners' clean vertices.
      for (size_t v = 0; v < piece.cleanVertex.size(); ++v)
        EXPECT_EQ(piece.mesh.positions[v], clean.mesh.positions[piece.cleanVertex[v]]);
      for (size_t f = 0; f < piece.mesh.faceCount(); ++f) {
        const uint32_t* mine = piece.mesh.face(f);
        const uint32_t* theirs = clean.mesh.face(piece.cleanFace[f]);
        ASSERT_EQ(piece.mesh.faceSize(f), clean.mesh.faceSize(piece.cleanFace[f]));
        for (size_t k = 0; k < piece.mesh.faceSize(f); ++k) EXPECT_EQ(piece.cleanVertex[mine[k]], theirs[k]);
      }
    }
    EXPECT_EQ(faces, c.pieceFaces);
    std::sort(cleanFaces.begin(), cleanFaces.end());
    EXPECT_EQ(std::adjacent_find(cleanFaces.begin(), cleanFaces.end()), cleanFaces.end());
    EXPECT_EQ(cleanFaces.size() + s.duplicateFaces, clean.mesh.faceCount());
    EXPECT_EQ(s.pieces[0].id, tubes[0].id);
    EXPECT_EQ(s.pieces[0].cleanFace[0], tubes[0].cleanFace[0]);
  }
}

TEST(ManifoldSplit, CounterpartsCutAndSplitAsDescribed) {
  // The plain T joint: 24 midline edges of 3 faces; 25 midline vertices, each in two fans (card, half card).
  const std::vector<Tube> t = splitTubes(cleaned(tubegen::makeCrossedCards(plainCard(), kHalfPi, true)));
  const ManifoldSplit tj = splitNonManifold(t[0]);
  EXPECT_EQ(tj.cutEdges, 24u);
  EXPECT_EQ(tj.splitVertices, 25u);
  // The fan: its one edge; both its vertices in three fans.
  const ManifoldSplit fan = splitNonManifold(splitTubes(cleaned(tubegen::makeEdgeFan(5, false)))[0]);
  EXPECT_EQ(fan.cutEdges, 1u);
  EXPECT_EQ(fan.splitVertices, 2u);
  EXPECT_EQ(fan.pieces[0].cleanFace, (std::vector<uint32_t>{0, 3}));
  EXPECT_EQ(fan.pieces[1].cleanFace, (std::vector<uint32_t>{1, 4}));
  EXPECT_EQ(fan.pieces[2].cleanFace, (std::vector<uint32_t>{2}));
  // The pinch: no edge cut, one vertex split.
  const ManifoldSplit pinch = splitNonManifold(splitTubes(cleaned(tubegen::makePinchedTubes(false)))[0]);
  EXPECT_EQ(pinch.cutEdges, 0u);
  EXPECT_EQ(pinch.splitVertices, 1u);
  // A double-sided card: only the duplicates go; nothing is left to cut.
  const ManifoldSplit twice = splitNonManifold(splitTubes(cleaned(tubegen::makeDoubleSidedCard(plainCard())))[0]);
  EXPECT_EQ(twice.cutEdges, 0u);
  EXPECT_EQ(twice.splitVertices, 0u);
}

TEST(ManifoldSplit, ManifoldTubesAndTheirIdsAreUntouched) {
  // A good tube, crossed cards, a good card: the manifold two keep ids 0 and 2 and every byte; the crossing's
  // second card is tube 3.
  tubegen::TubeSpec spec;
  spec.around = 12;
  spec.along = 20;
  PolyMesh crossed = tubegen::makeCrossedCards(plainCard(), kHalfPi, false), card = tubegen::makeShapedCard(plainCard());
  for (Vec3& p : crossed.positions) p += Vec3(3, 0, 0);
  for (Vec3& p : card.positions) p += Vec3(-3, 0, 0);
  const CleanMesh clean = cleaned(tubegen::merge({tubegen::makeTube(spec), crossed, card}));
  const std::vector<Tube> before = splitTubes(clean), after = splitNonManifoldTubes(before);
  ASSERT_EQ(before.size(), 3u);
  ASSERT_EQ(after.size(), 4u);
  // The pipeline's call: the topology of each tube in, of each result out.
  std::vector<Topology> topo;
  for (const Tube& t : before) topo.push_back(analyzeTopology(t.mesh));
  const std::vector<Tube> same = splitNonManifoldTubes(before, &topo);
  ASSERT_EQ(topo.size(), 4u);
  for (size_t i = 0; i < same.size(); ++i) {
    expectSameTube(same[i], after[i]);
    const Topology t = analyzeTopology(same[i].mesh);
    EXPECT_TRUE(topo[i].manifold());
    EXPECT_EQ(topo[i].edges, t.edges);
    EXPECT_EQ(topo[i].boundaryLoops, t.boundaryLoops);
  }
  for (size_t i = 0; i < after.size(); ++i) EXPECT_EQ(after[i].id, int(i));
  expectSameTube(after[0], before[0]);
  expectSameTube(after[2], before[2]);
  const std::string warning =
      "non-manifold tube 1 became 2 manifold pieces (tubes 1, 3): cut 24 edges shared by more than two faces, split "
      "25 vertices";
  EXPECT_EQ(after[1].warnings, std::vector<std::string>{warning});
  EXPECT_EQ(after[3].warnings, std::vector<std::string>{warning});

  // Whole grooms without a non-manifold piece: the same tubes, so the same strands (checksums unchanged).
  for (const PolyMesh& m : {tubegen::makeSampleGroom(), tubegen::makeBenchmarkGroom(8), tubegen::makeTorus(1.5, 0.4, 16, 48),
                            tubegen::makeShapedCard(tubegen::irregularNonManifoldCard()), tubegen::makeBranching(12, 30)}) {
    const std::vector<Tube> plain = splitTubes(cleaned(m)), split = splitNonManifoldTubes(plain);
    ASSERT_EQ(split.size(), plain.size());
    for (size_t i = 0; i < plain.size(); ++i) expectSameTube(split[i], plain[i]);
  }
}

TEST(ManifoldSplit, WarningNamesTheDuplicatesAndThePieces) {
  const std::vector<Tube> t = splitNonManifoldTubes(splitTubes(cleaned(tubegen::makeDoubleSidedCard(plainCard()))));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].warnings,
            std::vector<std::string>{"non-manifold tube 0 became 1 manifold piece (tube 0): dropped 144 duplicate faces"});
  const std::vector<Tube> fan = splitNonManifoldTubes(splitTubes(cleaned(tubegen::makeEdgeFan(6, true))));
  ASSERT_EQ(fan.size(), 3u);
  EXPECT_EQ(fan[2].warnings, std::vector<std::string>{"non-manifold tube 0 became 3 manifold pieces (tubes 0, 1, 2): "
                                                      "cut 1 edge shared by more than two faces, split 2 vertices"});
  // More than two extra ids are a range.
  const std::vector<Tube> eight = splitNonManifoldTubes(splitTubes(cleaned(tubegen::makeEdgeFan(8, false))));
  ASSERT_EQ(eight.size(), 4u);
  EXPECT_EQ(eight[3].warnings, std::vector<std::string>{"non-manifold tube 0 became 4 manifold pieces (tubes 0, 1–3): "
                                                        "cut 1 edge shared by more than two faces, split 2 vertices"});
}

TEST(ManifoldSplit, EveryPieceGroomsOnItsOwnSurface) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Pipeline p;
    ASSERT_TRUE(p.loadMesh(tubegen::toObj(c.mesh), "obj").ok());
    ASSERT_TRUE(p.setParams(params()).ok());
    ASSERT_TRUE(p.run().ok());
    const json st = json::parse(p.statsJson());
    ASSERT_EQ(st["tubes"].size(), c.pieceFaces.size());
    for (const json& t : st["tubes"]) {
      EXPECT_EQ(t["status"], "ok") << t.dump();
      EXPECT_EQ(t["strands"], 100);
      EXPECT_EQ(t["warnings"].size(), 1u);
    }
    // The pieces the pipeline grooms, rebuilt here the same way (deterministic).
    const std::vector<Tube> pieces = splitNonManifoldTubes(splitTubes(cleaned(c.mesh)));
    const StrandBuffers& b = p.buffers();
    double worst = 0, worstOuter = 0, worstRadius = 0, worstLow = 0;
    for (size_t k = 0; k + 1 < b.offsets.size(); ++k) {
      const PolyMesh& own = pieces[b.tube[k]].mesh;
      for (uint32_t q = b.offsets[k]; q < b.offsets[k + 1]; ++q) {
        const Vec3 x(b.positions[3 * q], b.positions[3 * q + 1], b.positions[3 * q + 2]);
        if (c.card) {
          const double d = meshdist::distanceToMesh(own, x);
          worst = std::max(worst, d);
          if (b.flags[k] & kStrandOuter) worstOuter = std::max(worstOuter, d);
          if (x.z() < 2.0) worstLow = std::max(worstLow, d);
        } else {  // tube 0 runs along z at x = 0, tube 1 at x = 0.6; radius 0.3
          const double cx = b.tube[k] == 0 ? 0.0 : 0.6;
          worstRadius = std::max(worstRadius, std::hypot(x.x() - cx, x.y()));
        }
      }
    }
    if (c.card && !c.irregular) {  // flat cards, flat triangles: on the surface to float precision
      EXPECT_LT(worst, 1e-6) << worst;
    } else if (c.card) {
      // Outer strands lie on the piece along their whole length. Inner ones cut chords: across the forked tip's
      // V notch (cards_test.cpp: left for later), and across the slight twist of the turned copy and the folds
      // of the fan's bent pairs (below the notch, z < 2). Measured: 0.116–0.129 and 0.014–0.018.
      EXPECT_LT(worstOuter, 1e-3) << worstOuter;
      EXPECT_LT(worst, 0.15) << worst;
      EXPECT_LT(worstLow, 0.025) << worstLow;
    } else {  // inside the 12-gon of radius 0.3; jittered by up to 0.01 per axis
      EXPECT_LT(worstRadius, c.irregular ? 0.3 + 0.0142 : 0.3 + 1e-6) << worstRadius;
    }
  }
}

TEST(ManifoldSplit, FieldValuesListEveryPiecesCopy) {
  // The crossed cards' midline vertices belong to both cards: each card lists them.
  const PolyMesh m = tubegen::makeCrossedCards(plainCard(), kHalfPi, false);
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(m).ok());
  ASSERT_TRUE(p.setParams(params()).ok());
  ASSERT_TRUE(p.run().ok());
  const json f = json::parse(p.fieldJson());
  ASSERT_EQ(f["tubes"].size(), 2u);
  const size_t card = tubegen::makeShapedCard(plainCard()).vertexCount();  // 7 × 25
  // Each card lists every file vertex welded into one of its vertices: its own 175 and the other card's 25
  // midline vertices.
  EXPECT_EQ(f["tubes"][0]["vertices"].size(), card + 25);
  EXPECT_EQ(f["tubes"][1]["vertices"].size(), card + 25);
  EXPECT_EQ(f["tubes"][0]["values"].size(), f["tubes"][0]["vertices"].size());
}
