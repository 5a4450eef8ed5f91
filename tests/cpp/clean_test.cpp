// Cleaning and tube splitting (docs/method.md §1): weld, repeat removal, collapsed/degenerate/unreferenced drops,
// non-finite vertices kept and flagged, connected components.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hairtubes/io.h"
#include "hairtubes/mesh.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

std::vector<uint32_t> faceOf(const PolyMesh& m, size_t f) { return {m.face(f), m.face(f) + m.faceSize(f)}; }

CleanMesh mustClean(const PolyMesh& m, double tol = 1e-6) {
  Result<CleanMesh> r = cleanMesh(m, tol);
  EXPECT_TRUE(r.ok()) << r.status.message;
  return r.value;
}

// An axis-aligned unit cube of 6 quads (outward normals), shifted by `o`.
PolyMesh cube(const Vec3& o = Vec3::Zero()) {
  PolyMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back(o + Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  for (auto f : std::vector<std::vector<uint32_t>>{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}})
    m.addFace(f);
  return m;
}

}  // namespace

TEST(Clean, DuplicatedCoordinatesWeld) {
  PolyMesh m;  // two triangles sharing an edge, stored as a triangle soup
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  m.vertexColor = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(9, 9, 9), Vec3(8, 8, 8), Vec3(0, 0, 0)};
  m.addFace({0, 1, 2});
  m.addFace({3, 4, 5});
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.vertexCount(), 4u);
  EXPECT_EQ(c.report.weldedVertices, 2u);
  EXPECT_EQ(faceOf(c.mesh, 1), (std::vector<uint32_t>{0, 2, 3}));
  EXPECT_EQ(c.fileToClean, (std::vector<int32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(c.cleanToFile, (std::vector<uint32_t>{0, 1, 2, 5}));
  EXPECT_EQ(c.mesh.vertexColor[2], Vec3(0, 0, 1));  // the representative's (lowest file index) colour
  EXPECT_EQ(c.cleanFaceToFile, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(splitTubes(c).size(), 1u);
}

namespace {
// The weld's rule by brute force: a vertex joins the lowest earlier representative within tol. The clean mesh must
// weld exactly those (between `fewest` and `most` of them: the cloud tests what it means to).
void expectWeldsLikeBruteForce(const PolyMesh& m, double tol, size_t fewest, size_t most) {
  std::vector<uint32_t> ref(m.positions.size());
  size_t welded = 0;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    ref[i] = uint32_t(i);
    for (size_t r = 0; r < i; ++r)
      if (ref[r] == r && (m.positions[r] - m.positions[i]).norm() <= tol) { ref[i] = uint32_t(r); break; }
    welded += ref[i] != i;
  }
  ASSERT_GT(welded, fewest);
  ASSERT_LT(welded, most);
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.report.weldedVertices, welded);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(c.fileToClean[i], c.fileToClean[ref[i]]) << i;
    EXPECT_EQ(c.cleanToFile[size_t(c.fileToClean[i])], ref[i]) << i;
  }
}
}  // namespace

TEST(Clean, WeldMatchesBruteForce) {
  // Clusters of 3 points jittered by up to ±0.6 tol per axis, at every phase relative to any grid: some pairs
  // weld, some do not, some chain. The rule: a vertex joins the lowest earlier representative within tol.
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1000, 1000, 1000)};  // anchors; the diagonal fixes tol
  const double tol = 1e-6 * std::sqrt(3.0) * 1000;
  uint64_t state = 12345;
  auto jitter = [&] {  // deterministic, in [-0.6, 0.6]
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (double(state >> 11) / 9007199254740992.0 - 0.5) * 1.2;
  };
  for (int k = 0; k < 400; ++k) {
    const Vec3 centre(1 + k * 0.37 * tol, 2 + k * 2.0, 3 + k * 0.71 * tol);
    for (int j = 0; j < 3; ++j) m.positions.push_back(centre + tol * Vec3(jitter(), jitter(), jitter()));
  }
  for (uint32_t v = 2; v < m.positions.size(); ++v) m.addFace({v, 0, 1});
  expectWeldsLikeBruteForce(m, tol, 200, 800);
}

TEST(Clean, TaperedTipBecomesTriangles) {
  // A ring of 6 vertices joined by quads to a "ring" of 6 coincident vertices (radius tapered to 0).
  PolyMesh m;
  const int n = 6;
  for (int i = 0; i < n; ++i) m.positions.emplace_back(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0);
  for (int i = 0; i < n; ++i) m.positions.emplace_back(0, 0, 1);
  for (uint32_t i = 0; i < uint32_t(n); ++i) m.addFace({i, (i + 1) % n, n + (i + 1) % n, n + i});
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.vertexCount(), size_t(n + 1));
  EXPECT_EQ(c.report.weldedVertices, size_t(n - 1));
  EXPECT_EQ(c.report.repeatedCornersRemoved, size_t(n));
  ASSERT_EQ(c.mesh.faceCount(), size_t(n));
  for (size_t f = 0; f < c.mesh.faceCount(); ++f) {
    EXPECT_EQ(c.mesh.faceSize(f), 3u);
    EXPECT_GT(faceVectorArea(c.mesh, f).norm(), 0.1);
  }
  // The same through tubegen's Cap::Point: every face left has a real area.
  tubegen::TubeSpec spec;
  spec.around = 12;
  spec.along = 10;
  spec.tipCap = tubegen::Cap::Point;
  const PolyMesh tube = tubegen::makeTube(spec);
  const CleanMesh ct = mustClean(tube);
  EXPECT_GT(ct.report.weldedVertices, 0u);
  EXPECT_LT(ct.mesh.vertexCount(), tube.vertexCount());
  double mean = 0;
  for (size_t f = 0; f < ct.mesh.faceCount(); ++f) mean += faceVectorArea(ct.mesh, f).norm() / ct.mesh.faceCount();
  for (size_t f = 0; f < ct.mesh.faceCount(); ++f) EXPECT_GT(faceVectorArea(ct.mesh, f).norm(), 1e-6 * mean);
  EXPECT_EQ(splitTubes(ct).size(), 1u);
}

TEST(Clean, CollapsedDegenerateAndUnreferencedDropped) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(2, 0, 0), Vec3(7, 7, 7)};
  m.addFace({0, 1, 2, 3});  // kept
  m.addFace({0, 1, 0, 2});  // non-consecutive repeat: dropped
  m.addFace({0, 0, 1, 1});  // two distinct vertices after repeat removal: dropped
  m.addFace({0, 1, 4});     // collinear, zero area: dropped
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.faceCount(), 1u);
  EXPECT_EQ(c.report.collapsedFacesDropped, 2u);
  EXPECT_EQ(c.report.repeatedCornersRemoved, 2u);
  EXPECT_EQ(c.report.degenerateFacesDropped, 1u);
  EXPECT_EQ(c.report.unreferencedVerticesDropped, 2u);  // vertex 4 (only in the sliver) and 5 (in nothing)
  EXPECT_EQ(c.mesh.vertexCount(), 4u);
  EXPECT_EQ(c.fileToClean[4], -1);
  EXPECT_EQ(c.fileToClean[5], -1);
  EXPECT_EQ(c.cleanFaceToFile, (std::vector<uint32_t>{0}));
}

TEST(Clean, TubegenDegenerateFixture) {
  Result<PolyMesh> r = readObj(tubegen::degenerateFacesObj());
  ASSERT_TRUE(r.ok()) << r.status.message;
  const CleanMesh c = mustClean(r.value);
  EXPECT_EQ(c.report.degenerateFacesDropped, 1u);
  EXPECT_EQ(c.report.collapsedFacesDropped, 3u);
  EXPECT_EQ(c.report.unreferencedVerticesDropped, 1u);  // the sliver's midpoint
  EXPECT_EQ(c.mesh.faceCount(), r.value.faceCount() - 4);
  EXPECT_EQ(splitTubes(c).size(), 1u);
}

TEST(Clean, NonFiniteVertexKeptAndFlagged) {
  PolyMesh a = cube(), b = cube(Vec3(3, 0, 0));
  b.positions[5].y() = std::numeric_limits<double>::quiet_NaN();
  b.positions.push_back(b.positions[5]);  // a second NaN vertex: never welded to the first
  b.faceVerts[b.faceStart[5]] = 8;        // face {1,3,7,5} now starts at the copy
  PolyMesh m = tubegen::merge({a, b});
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.faceCount(), 12u);
  EXPECT_EQ(c.report.nonFiniteVertices, 2u);
  EXPECT_EQ(c.report.weldedVertices, 0u);
  EXPECT_EQ(c.report.degenerateFacesDropped, 0u);
  const std::vector<Tube> tubes = splitTubes(c);
  ASSERT_EQ(tubes.size(), 2u);
  EXPECT_FALSE(tubes[0].hasNonFinite);
  EXPECT_TRUE(tubes[1].hasNonFinite);
  const TubeReport rep = validateTube(tubes[1], analyzeTopology(tubes[1].mesh));
  EXPECT_TRUE(rep.nonFinite);
  ASSERT_FALSE(rep.warnings.empty());
  EXPECT_EQ(rep.warnings[0], "2 vertices with non-finite coordinates");
}

TEST(Clean, TubegenNaNFixture) {
  Result<PolyMesh> r = readObj(tubegen::badNaNObj());
  ASSERT_TRUE(r.ok()) << r.status.message;
  const CleanMesh c = mustClean(r.value);
  EXPECT_EQ(c.report.nonFiniteVertices, 1u);
  const std::vector<Tube> tubes = splitTubes(c);
  ASSERT_EQ(tubes.size(), 2u);
  EXPECT_FALSE(tubes[0].hasNonFinite);
  EXPECT_TRUE(tubes[1].hasNonFinite);
}

TEST(Clean, UVSeamsWeldAndKeepCornerUVs) {
  // Two quads side by side; the middle edge's vertices are duplicated (a UV seam) with different UVs.
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                 Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(1, 1, 0)};
  m.addFace({0, 1, 2, 3});
  m.addFace({4, 5, 6, 7});
  m.cornerUV = {Vec2(0, 0), Vec2(.5, 0), Vec2(.5, 1), Vec2(0, 1), Vec2(.6, 0), Vec2(1, 0), Vec2(1, 1), Vec2(.6, 1)};
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.vertexCount(), 6u);
  EXPECT_EQ(faceOf(c.mesh, 1), (std::vector<uint32_t>{1, 4, 5, 2}));
  EXPECT_EQ(c.mesh.cornerUV, m.cornerUV);
  const std::vector<Tube> tubes = splitTubes(c);
  ASSERT_EQ(tubes.size(), 1u);
  EXPECT_EQ(tubes[0].mesh.cornerUV, m.cornerUV);
  const Topology t = analyzeTopology(tubes[0].mesh);
  ASSERT_EQ(t.boundaryLoops.size(), 1u);
  EXPECT_EQ(t.boundaryLoops[0].size(), 6u);
}

TEST(Clean, UVsFollowTheirCornersThroughRepeatRemoval) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.addFace({0, 1, 2, 3});  // 1 and 2 weld: the corner of 2 goes, its UV with it
  m.cornerUV = {Vec2(0, 0), Vec2(1, 0), Vec2(9, 9), Vec2(0, 1)};
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.mesh.cornerUV, (std::vector<Vec2>{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}));
}

TEST(Clean, FailsOnEmptyOrInvalid) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  m.addFace({0, 1, 2});  // zero area only
  EXPECT_EQ(cleanMesh(m).status.code, StatusCode::EmptyMesh);
  EXPECT_EQ(cleanMesh(PolyMesh{}).status.code, StatusCode::EmptyMesh);
  EXPECT_EQ(cleanMesh(cube(), -1).status.code, StatusCode::InvalidArgument);
  PolyMesh bad = cube();
  bad.faceVerts[0] = 99;
  EXPECT_EQ(cleanMesh(bad).status.code, StatusCode::InvalidArgument);
}

TEST(Clean, WarningsCarriedThrough) {
  PolyMesh m = cube();
  m.warnings = {"UVs dropped: 1 of 6 faces have no vt indices"};
  EXPECT_EQ(mustClean(m).mesh.warnings, m.warnings);
}

TEST(SplitTubes, ThreeCubesInFileOrder) {
  // Interleave the faces so the second cube's face comes first in the file.
  const PolyMesh a = cube(), b = cube(Vec3(5, 0, 0)), c = cube(Vec3(0, 5, 0));
  PolyMesh merged = tubegen::merge({a, b, c});
  PolyMesh m;
  m.positions = merged.positions;
  const std::vector<size_t> order = {6, 0, 12, 7, 1, 13, 8, 2, 14, 9, 3, 15, 10, 4, 16, 11, 5, 17};
  for (size_t f : order) m.addFace(faceOf(merged, f));
  const CleanMesh clean = mustClean(m);
  const std::vector<Tube> tubes = splitTubes(clean);
  ASSERT_EQ(tubes.size(), 3u);
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(tubes[size_t(t)].id, t);
    EXPECT_EQ(tubes[size_t(t)].mesh.vertexCount(), 8u);
    EXPECT_EQ(tubes[size_t(t)].mesh.faceCount(), 6u);
    EXPECT_EQ(analyzeTopology(tubes[size_t(t)].mesh).euler, 2);
  }
  EXPECT_EQ(tubes[0].mesh.positions[0], Vec3(5, 0, 0));   // cube b came first
  EXPECT_EQ(tubes[1].mesh.positions[0], Vec3(0, 0, 0));
  EXPECT_EQ(tubes[0].cleanFace, (std::vector<uint32_t>{0, 3, 6, 9, 12, 15}));
  // Local numbering in order of first appearance: the first face is 0 1 2 3.
  EXPECT_EQ(faceOf(tubes[0].mesh, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(tubes[0].cleanVertex[0], uint32_t(clean.fileToClean[8]));
  for (const Tube& t : tubes)
    for (size_t v = 0; v < t.mesh.vertexCount(); ++v)
      EXPECT_EQ(t.mesh.positions[v], clean.mesh.positions[t.cleanVertex[v]]);
}

TEST(SplitTubes, SeparateCapStaysItsOwnTube) {
  tubegen::TubeSpec spec;
  spec.around = 8;
  spec.along = 6;
  spec.tipCap = tubegen::Cap::Separate;
  const std::vector<Tube> tubes = splitTubes(mustClean(tubegen::makeTube(spec)));
  // The cap sits on duplicated vertices: the weld joins it to the tube (it coincides with the end ring).
  ASSERT_EQ(tubes.size(), 1u);
  const Topology t = analyzeTopology(tubes[0].mesh);
  EXPECT_EQ(t.boundaryLoops.size(), 1u);
  EXPECT_TRUE(t.manifold());
}

TEST(Clean, ZeroToleranceWeldsExactDuplicatesOnly) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-0.0, 0, 0), Vec3(1, 1, 1e-12), Vec3(0, 1, 0)};
  m.addFace({0, 1, 2});
  m.addFace({3, 4, 5});
  const CleanMesh c = mustClean(m, 0.0);
  EXPECT_EQ(c.report.weldedVertices, 1u);  // -0 and +0 are the same point; 1e-12 apart is not
  EXPECT_EQ(c.fileToClean[3], 0);
  EXPECT_NE(c.fileToClean[4], c.fileToClean[2]);
}

namespace {

// 16 around × 12 rings of quads along z, radius r, length L (the adversarial corpus's scaled tube).
PolyMesh thinTube(double r, double length, uint32_t firstVertex = 0, const Vec3& at = Vec3::Zero()) {
  PolyMesh m;
  const int around = 16, along = 12;
  for (int k = 0; k < along; ++k)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * i / around;
      m.positions.push_back(at + Vec3(r * std::cos(a), r * std::sin(a), length * k / (along - 1)));
    }
  for (uint32_t k = 0; k + 1 < uint32_t(along); ++k)
    for (uint32_t i = 0; i < uint32_t(around); ++i) {
      const uint32_t a = firstVertex + k * around + i, b = firstVertex + k * around + (i + 1) % around;
      m.addFace({a, b, b + around, a + around});
    }
  return m;
}

void append(PolyMesh& into, const PolyMesh& part) {
  const uint32_t base = uint32_t(into.positions.size());
  into.positions.insert(into.positions.end(), part.positions.begin(), part.positions.end());
  for (size_t f = 0; f < part.faceCount(); ++f) {
    std::vector<uint32_t> corners = faceOf(part, f);
    for (uint32_t& c : corners) c += base;
    into.addFace(corners);
  }
}

}  // namespace

// docs/method.md §1: a piece's weld distance is capped at 1e-3 of its thickness (area / box diagonal), so a tube
// of radius 1e-9 and length 1e6 (global distance 1e-6 × 1e6 = 1, 4e-10 between its vertices) stays a tube.
TEST(Clean, ThinPieceWeldCappedByItsThickness) {
  const PolyMesh thin = thinTube(1e-9, 1e6);
  const CleanMesh c = mustClean(thin);
  EXPECT_EQ(c.report.weldedVertices, 0u);
  EXPECT_EQ(c.mesh.vertexCount(), thin.vertexCount());
  EXPECT_EQ(c.mesh.faceCount(), thin.faceCount());
  ASSERT_EQ(splitTubes(c).size(), 1u);

  // Beside it, an ordinary tube still welds at the global distance (its exact and near duplicates), and the thin
  // tube's exactly duplicated seam still welds: a pair welds within the smaller of its two distances.
  PolyMesh m = thinTube(1e-9, 1e6);
  PolyMesh fat = thinTube(500, 4000, 0, Vec3(2000, 0, 0));  // thickness ≈ 3,000: its cap (3) is above global (1)
  const size_t fatFirst = m.positions.size();
  append(m, fat);
  const double global = 1e-6 * boundingBoxDiagonal(m);
  m.positions.push_back(m.positions[fatFirst + 3] + Vec3(0.4 * global, 0, 0));  // near the fat tube's vertex 3
  m.positions.push_back(m.positions[5] + Vec3(0, 0, 1e-3));                     // 1e-3 from the thin tube's vertex 5
  m.positions.push_back(m.positions[7]);                                       // exactly the thin tube's vertex 7
  const uint32_t nearFat = uint32_t(m.positions.size() - 3), nearThin = nearFat + 1, sameThin = nearFat + 2;
  m.addFace({uint32_t(fatFirst + 3), uint32_t(fatFirst + 4), nearFat});  // each joins its tube's piece
  m.addFace({5, 6, nearThin});
  m.addFace({7, 8, sameThin});
  const CleanMesh mixed = mustClean(m);
  EXPECT_EQ(mixed.fileToClean[nearFat], mixed.fileToClean[fatFirst + 3]);
  EXPECT_NE(mixed.fileToClean[nearThin], mixed.fileToClean[5]);
  EXPECT_EQ(mixed.fileToClean[sameThin], mixed.fileToClean[7]);
  EXPECT_EQ(mixed.report.weldedVertices, 2u);
}

// Pieces are whole: a face whose first corner's set is joined to two others in turn joins all three. (The union
// once kept the first corner's root from before the first join, re-parented it at the second, and lost the first:
// here the sliver T0 stayed a piece of its own, its cap 5e-7, and its vertex's near copy did not weld.)
TEST(Clean, PieceJoinsEverySetOfAFace) {
  PolyMesh m;
  const double w = 1e-3;  // three slivers of width w and length 1; alone each is 5e-4 thick, its cap 5e-7
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, w, 0),      // T0
                 Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(2, 1 + w, 0),  // T1
                 Vec3(0, 1, 0), Vec3(0, 2, 0), Vec3(w, 2, 0)};     // T2
  m.addFace({0, 1, 2});
  m.addFace({3, 4, 5});
  m.addFace({6, 7, 8});
  m.addFace({6, 0, 3});  // J: a fat triangle joining the three (its first corner's set has the largest root)
  const uint32_t near = uint32_t(m.positions.size());
  m.positions.push_back(m.positions[1] + Vec3(0, 0, 1e-5));  // 1e-5 from T0's vertex 1
  m.addFace({1, 2, near});                                   // a sliver: in T0's piece
  const uint32_t anchor = uint32_t(m.positions.size());      // far away: the global distance 1.7e-4
  m.positions.push_back(Vec3(100, 100, 100));
  m.positions.push_back(Vec3(101, 100, 100));
  m.positions.push_back(Vec3(100, 101, 100));
  m.addFace({anchor, anchor + 1, anchor + 2});
  // The joined piece is 0.2 thick (cap 2e-4, above the global distance): the near copy welds.
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.fileToClean[near], c.fileToClean[1]);
  EXPECT_EQ(c.report.weldedVertices, 1u);
}

// The rule against brute force, with pieces of many thicknesses (so many grid levels) and a crowd of tiny
// triangles in one cell of the global grid: vertex i joins the lowest earlier representative r with
// |p_i − p_r| ≤ min(d_i, d_r), d of a vertex = min(global, 1e-3 × thickness of its piece).
TEST(Clean, CappedWeldMatchesBruteForce) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(100, 100, 100), Vec3(100, 0, 0)};
  m.addFace({0, 1, 2});  // the big triangle fixes the global distance
  uint64_t state = 777;
  auto uniform = [&] {  // deterministic, in [0, 1)
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  for (int piece = 0; piece < 60; ++piece) {
    // A thin triangle of width w: thickness about w / 2; then jittered copies of its corners, each joined to the
    // piece by a sliver, at distances around the piece's cap (1e-3 × w / 2).
    const double w = std::ldexp(1.0, -8 - piece % 22), len = 1;  // caps of 1e-5 to 1e-12: all on grids
    const Vec3 o(1 + 1e-4 * uniform(), 2 + 1e-4 * uniform(), 3 + 1e-4 * uniform());  // all in one small region
    const uint32_t a = uint32_t(m.positions.size());
    m.positions.push_back(o);
    m.positions.push_back(o + Vec3(len, 0, 0));
    m.positions.push_back(o + Vec3(0, w, 0));
    m.addFace({a, a + 1, a + 2});
    for (int j = 0; j < 6; ++j) {
      const double scale = 1e-3 * w * 0.5 * (0.25 + 2 * uniform());
      const uint32_t near = uint32_t(m.positions.size());
      m.positions.push_back(m.positions[a + uint32_t(j % 3)] + scale * Vec3(uniform() - 0.5, uniform() - 0.5, uniform()));
      m.addFace({a + uint32_t(j % 3), a + uint32_t((j + 1) % 3), near});  // a sliver: adds next to no area
    }
  }
  // 2,000 tiny separate triangles crowded into a box of 1e-5: each its own piece, all in one global cell. Every
  // tenth starts at an exact copy of the previous one's first corner and turns the other way: the two are one
  // piece through that copy (its weld takes its first copy's representative).
  for (int k = 0; k < 2000; ++k) {
    const uint32_t a = uint32_t(m.positions.size());
    const bool copy = k % 10 == 9;
    const Vec3 o = copy ? m.positions[a - 3] : Vec3(50 + 1e-5 * uniform(), 50 + 1e-5 * uniform(), 50 + 1e-5 * uniform());
    m.positions.push_back(o);
    m.positions.push_back(o + Vec3(copy ? -1e-7 : 1e-7, 0, 0));
    m.positions.push_back(o + Vec3(0, copy ? -1e-7 : 1e-7, 0));
    m.addFace({a, a + 1, a + 2});
  }

  // The reference: pieces, thickness and distances as §1 states them, then the quadratic rule.
  const size_t n = m.positions.size();
  std::vector<uint32_t> parent(n);
  for (uint32_t v = 0; v < n; ++v) parent[v] = v;
  auto root = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x];
    return x;
  };
  for (size_t f = 0; f < m.faceCount(); ++f)
    for (size_t c = 1; c < m.faceSize(f); ++c) {
      const uint32_t x = root(m.face(f)[0]), y = root(m.face(f)[c]);
      parent[std::max(x, y)] = std::min(x, y);
    }
  for (uint32_t v = 0; v < n; ++v)  // and through identical positions (every vertex here is in a face)
    for (uint32_t w = 0; w < v; ++w)
      if (m.positions[w] == m.positions[v]) {
        const uint32_t x = root(v), y = root(w);
        parent[std::max(x, y)] = std::min(x, y);
        break;
      }
  std::vector<double> area(n, 0);
  std::vector<Vec3> lo(n, Vec3::Constant(1e300)), hi(n, Vec3::Constant(-1e300));
  for (size_t f = 0; f < m.faceCount(); ++f) {
    const uint32_t* v = m.face(f);
    const Vec3 e = (m.positions[v[1]] - m.positions[v[0]]).cross(m.positions[v[2]] - m.positions[v[0]]);
    area[root(v[0])] += 0.5 * e.norm();
  }
  for (uint32_t v = 0; v < n; ++v) lo[root(v)] = lo[root(v)].cwiseMin(m.positions[v]), hi[root(v)] = hi[root(v)].cwiseMax(m.positions[v]);
  const double global = 1e-6 * boundingBoxDiagonal(m);
  std::vector<double> d(n);
  size_t capped = 0;
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t r = root(v);
    d[v] = std::min(global, 1e-3 * area[r] / (hi[r] - lo[r]).norm());
    capped += d[v] < global;
  }
  ASSERT_GT(capped, n / 2);
  std::vector<uint32_t> ref(n);
  size_t welded = 0;
  for (size_t i = 0; i < n; ++i) {
    ref[i] = uint32_t(i);
    for (size_t r = 0; r < i; ++r)
      if (ref[r] == r && (m.positions[r] - m.positions[i]).norm() <= std::min(d[i], d[r])) {
        ref[i] = uint32_t(r);
        break;
      }
    welded += ref[i] != i;
  }
  ASSERT_GT(welded, 260u);   // the 200 exact copies and some jittered ones weld ...
  ASSERT_LT(welded, 500u);   // ... and other jittered ones do not
  const CleanMesh c = mustClean(m);
  EXPECT_EQ(c.report.weldedVertices, welded);
  for (size_t i = 0; i < n; ++i) {
    if (c.fileToClean[i] < 0) continue;  // a sliver whose corner welded away
    EXPECT_EQ(c.fileToClean[i], c.fileToClean[ref[i]]) << i;
    EXPECT_EQ(c.cleanToFile[size_t(c.fileToClean[i])], ref[i]) << i;
  }
}

// A triangle soup (STL: every face its own corners) is one piece through its copies' identical positions, not a
// crowd of one-face pieces: so when some copies differ by float noise (here every other vertex around each ring, a
// relative 1e-7 in each face that uses it) and the faces are small (one face's cap, 1e-3 of its thickness, is below
// that noise), the soup still welds exactly as its indexed twin (docs/method.md §1).
TEST(Clean, NoisySoupWeldsLikeItsIndexedTwin) {
  tubegen::TubeSpec s;
  s.radius = 0.01;
  s.length = 10;
  s.around = 64;
  s.along = 201;
  s.faces = tubegen::Faces::Triangles;
  const PolyMesh indexed = tubegen::makeTube(s);
  uint64_t state = 99;
  auto noise = [&] {  // deterministic, a relative ±1e-7
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return 1 + 1e-7 * (2 * double(state >> 11) / 9007199254740992.0 - 1);
  };
  PolyMesh soup;
  double largestNoise = 0;
  for (size_t f = 0; f < indexed.faceCount(); ++f) {
    std::vector<uint32_t> corners;
    for (size_t c = 0; c < indexed.faceSize(f); ++c) {
      const uint32_t v = indexed.face(f)[c];
      Vec3 p = indexed.positions[v];
      if (v % uint32_t(s.around) % 2 == 1) {
        const Vec3 q(p.x() * noise(), p.y() * noise(), p.z() * noise());
        largestNoise = std::max(largestNoise, (q - p).norm());
        p = q;
      }
      corners.push_back(uint32_t(soup.positions.size()));
      soup.positions.push_back(p);
    }
    soup.addFace(corners);
  }
  // One face alone would be too thin to weld its noisy copies; the soup's global distance holds them.
  const uint32_t* f0 = indexed.face(0);
  const Vec3 a = indexed.positions[f0[0]], b = indexed.positions[f0[1]], c = indexed.positions[f0[2]];
  Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  const double faceCap = 1e-3 * 0.5 * (b - a).cross(c - a).norm() / (hi - lo).norm();
  const double global = 1e-6 * boundingBoxDiagonal(soup);
  ASSERT_LT(faceCap, 0.5 * largestNoise);
  ASSERT_LT(largestNoise, 0.5 * global);

  const CleanMesh twin = mustClean(indexed), c2 = mustClean(soup);
  EXPECT_EQ(c2.mesh.vertexCount(), twin.mesh.vertexCount());
  EXPECT_EQ(c2.mesh.faceCount(), twin.mesh.faceCount());
  EXPECT_EQ(c2.report.weldedVertices, soup.vertexCount() - twin.mesh.vertexCount());
  ASSERT_EQ(splitTubes(c2).size(), 1u);
  // Corner by corner, the soup's clean vertices are the twin's, one to one (the same mesh; clean vertices keep file
  // order, so their numbers differ), and within the noise of them.
  std::vector<int32_t> toTwin(c2.mesh.vertexCount(), -1), fromTwin(twin.mesh.vertexCount(), -1);
  uint32_t corner = 0;
  for (size_t f = 0; f < indexed.faceCount(); ++f)
    for (size_t k = 0; k < indexed.faceSize(f); ++k, ++corner) {
      const int32_t mine = c2.fileToClean[corner], theirs = twin.fileToClean[indexed.face(f)[k]];
      ASSERT_GE(mine, 0);
      if (toTwin[size_t(mine)] < 0) toTwin[size_t(mine)] = theirs;
      if (fromTwin[size_t(theirs)] < 0) fromTwin[size_t(theirs)] = mine;
      ASSERT_EQ(toTwin[size_t(mine)], theirs) << "corner " << corner;
      ASSERT_EQ(fromTwin[size_t(theirs)], mine) << "corner " << corner;
      ASSERT_LT((c2.mesh.positions[size_t(mine)] - twin.mesh.positions[size_t(theirs)]).norm(), 2 * largestNoise);
    }

  // Identical positions join only vertices in faces: one in no face keeps the global distance (and is dropped).
  PolyMesh withLoose = soup;
  withLoose.positions.push_back(soup.positions[1]);
  EXPECT_EQ(mustClean(withLoose).mesh.vertexCount(), twin.mesh.vertexCount());
}

// The weld against brute force on a cloud laid out as files are (a walk with jumps, so the grid is coarser than
// the tolerance), with near-duplicates at every distance around tol, exact copies and ±0 copies, in mixed order.
TEST(Clean, WalkCloudWeldMatchesBruteForce) {
  PolyMesh m;
  m.positions = {Vec3(-1, -1, -1), Vec3(1, 1, 1)};  // anchors; the diagonal fixes tol
  const double tol = 1e-6 * std::sqrt(12.0);
  uint64_t state = 2024;
  auto uniform = [&] {  // deterministic, in [0, 1)
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  Vec3 walk(0, 0, 0);
  std::vector<Vec3> earlier;
  for (int k = 0; k < 3000; ++k) {
    walk += 40 * tol * Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    if (uniform() < 0.01) walk = Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    Vec3 p = walk;
    const double pick = uniform();
    if (pick < 0.05) p = Vec3(0.0, -0.0, walk.z());                 // ±0 in x, y: weld to each other
    else if (pick < 0.1 && !earlier.empty()) p = earlier[size_t(uniform() * double(earlier.size()))];  // a copy
    else if (pick < 0.4 && !earlier.empty())  // near an earlier one, 0.5–1.5 tol away (some weld, some not)
      p = earlier[size_t(uniform() * double(earlier.size()))] +
          tol * (0.5 + uniform()) * Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalized();
    earlier.push_back(p);
    m.positions.push_back(p);
  }
  for (uint32_t v = 2; v < m.positions.size(); ++v) m.addFace({v, 0, 1});
  ASSERT_NEAR(boundingBoxDiagonal(m), std::sqrt(12.0), 1e-12);
  expectWeldsLikeBruteForce(m, tol, 300, 1500);
}
