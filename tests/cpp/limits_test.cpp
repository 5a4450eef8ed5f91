// Limits before allocation and out of memory (issue 12): a groom over its strand memory is refused before any
// strand is built, naming the numbers; a tube over its vertex limit gets its own error without a solve; n-gons of
// more than 64 corners are triangulated first; a params document nested too deep is refused; and when the heap
// runs out mid-groom the error is clean and the next stats and run still work.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "hairtubes/isolines.h"
#include "hairtubes/params.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

// `count` short open tubes side by side (8 around, 6 along: a solve of milliseconds each).
PolyMesh smallGroom(int count) {
  std::vector<PolyMesh> parts;
  for (int i = 0; i < count; ++i) {
    tubegen::TubeSpec spec;
    spec.around = 8;
    spec.along = 6;
    spec.length = 2;
    spec.radius = 0.2;
    spec.origin = Vec3(1.0 * (i % 40), 1.0 * (i / 40), 0);
    parts.push_back(tubegen::makeTube(spec));
  }
  return tubegen::merge(parts);
}

GroomParams fixedRings(int hairs, int isolines) {
  GroomParams g;
  g.strands.hairsPerTube = hairs;
  g.rings.autoIsolines = false;
  g.rings.isolines = isolines;
  g.strands.upsample = 1;
  return g;
}


}  // namespace

TEST(StrandMemory, RefusedBeforeAnyStrandIsBuiltNamingTheNumbers) {
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(smallGroom(4)).ok());
  GroomParams g = fixedRings(200000, 32);
  g.limits.strandMemoryGB = 0.5;
  ASSERT_TRUE(p.setParams(g).ok());
  const Status s = p.run();
  EXPECT_EQ(s.code, StatusCode::ResourceLimit);
  // 4 × 200,000 × (32 points × 40 bytes + 80 bytes per strand) = 1.088e9 bytes.
  EXPECT_EQ(s.message,
            "groom needs 1.1 GB of strand buffers (4 tubes × 200,000 hairs × 32 points); the limit is 500 MB "
            "(limits.strandMemory) — lower hairs per tube or isolines");
  EXPECT_EQ(p.counters().strands, 0u);
  EXPECT_TRUE(p.buffers().positions.empty());
  for (const Status& t : p.tubeStatuses()) EXPECT_EQ(t.code, StatusCode::ResourceLimit);
  // N is a number: refused before any field was solved (checkStrandMemoryBeforeFields); within the limit it grooms.
  EXPECT_EQ(p.counters().fields, 0u);
  g.limits.strandMemoryGB = 1.1;
  ASSERT_TRUE(p.setParams(g).ok());
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(p.counters().fields, 4u);
  EXPECT_EQ(p.buffers().offsets.size(), 4u * 200000u + 1u);
  EXPECT_EQ(p.buffers().positions.size(), 4u * 200000u * 32u * 3u);
}

TEST(StrandMemory, TheDefaultLimitIsOneAndAHalfGigabytes) {
  EXPECT_EQ(GroomParams{}.limits.strandMemoryGB, 1.5);
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(smallGroom(400)).ok());
  ASSERT_TRUE(p.setParams(fixedRings(200000, 32)).ok());
  const auto t0 = std::chrono::steady_clock::now();
  const Status s = p.run();
  EXPECT_EQ(s.code, StatusCode::ResourceLimit);
  EXPECT_EQ(s.message,
            "groom needs 109 GB of strand buffers (400 tubes × 200,000 hairs × 32 points); the limit is 1.5 GB "
            "(limits.strandMemory) — lower hairs per tube or isolines");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

TEST(TubeVertices, ABiggerTubeGetsItsOwnErrorWithoutASolve) {
  tubegen::TubeSpec spec;  // 24 × 96 = 2,304 vertices
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(tubegen::merge({tubegen::makeTube(spec), smallGroom(1)})).ok());
  GroomParams g;
  g.limits.tubeVertices = 1000;
  ASSERT_TRUE(p.setParams(g).ok());
  ASSERT_TRUE(p.run().ok());  // a per-tube error: the other tube grooms
  const std::vector<Status> statuses = p.tubeStatuses();
  ASSERT_EQ(statuses.size(), 2u);
  EXPECT_EQ(statuses[0].code, StatusCode::ResourceLimit);
  EXPECT_EQ(statuses[0].message,
            "tube 0: 2,304 vertices; the limit is 1,000 per tube (limits.tubeVertices) — decimate it or split it "
            "into tubes");
  EXPECT_EQ(statuses[0].tube, 0);
  EXPECT_TRUE(statuses[1].ok()) << statuses[1].message;
  EXPECT_EQ(p.counters().operators, 1u);  // tube 1's only
  EXPECT_EQ(GroomParams{}.limits.tubeVertices, 250000);
}

// The rings of a 70-gon: 18 added vertices (every 4th corner, moved in) and the centre; 70 + 18 triangles in the
// band, 18 in the fan. Area, orientation and the file face kept; UVs and colours follow the positions.
TEST(LargeFaces, MoreThan64CornersAreTriangulatedKeepingAreaUVsAndColours) {
  PolyMesh m = tubegen::makeNgon(70);
  for (size_t c = 0; c < 70; ++c) m.cornerUV.emplace_back(m.positions[c].x(), m.positions[c].y());
  for (const Vec3& p : m.positions) m.vertexColor.push_back(0.5 * (p + Vec3::Ones()));
  Result<CleanMesh> clean = cleanMesh(m);
  ASSERT_TRUE(clean.ok());
  CleanMesh& c = clean.value;
  const Vec3 area = faceVectorArea(c.mesh, 0);
  const std::vector<LargeFace> large = triangulateLargeFaces(c);
  ASSERT_EQ(large.size(), 1u);
  EXPECT_EQ(large[0].cleanFace, 0u);
  EXPECT_EQ(large[0].fileFace, 0u);
  EXPECT_EQ(large[0].corners, 70u);
  EXPECT_EQ(large[0].addedVertices, 19u);
  EXPECT_EQ(large[0].triangles, 106u);
  const PolyMesh& t = c.mesh;
  ASSERT_EQ(t.vertexCount(), 89u);
  ASSERT_EQ(t.faceCount(), 106u);
  ASSERT_EQ(c.cleanFaceToFile, std::vector<uint32_t>(106, 0));
  ASSERT_EQ(c.cleanToFile.size(), 89u);
  ASSERT_EQ(c.nonFinite, std::vector<uint8_t>(89, 0));
  ASSERT_EQ(t.vertexColor.size(), 89u);
  for (size_t v = 70; v < 89; ++v) {
    EXPECT_EQ(c.cleanToFile[v], kNoFileVertex);
    EXPECT_NEAR((t.vertexColor[v] - 0.5 * (t.positions[v] + Vec3::Ones())).norm(), 0, 1e-12);
  }
  EXPECT_NEAR(t.positions[88].norm(), 0, 1e-12);  // the centre
  Vec3 sum = Vec3::Zero();
  double smallest = INFINITY, largest = 0;
  for (size_t f = 0; f < t.faceCount(); ++f) {
    ASSERT_EQ(t.faceSize(f), 3u);
    const Vec3 a = faceVectorArea(t, f);
    sum += a;
    EXPECT_GT(a.dot(area), 0) << "triangle " << f << " keeps the polygon's orientation";
    smallest = std::min(smallest, a.norm());
    largest = std::max(largest, a.norm());
    for (uint32_t k = t.faceStart[f]; k < t.faceStart[f + 1]; ++k) {
      const Vec3& p = t.positions[t.faceVerts[k]];
      EXPECT_NEAR((t.cornerUV[k] - Vec2(p.x(), p.y())).norm(), 0, 1e-12);
    }
  }
  EXPECT_NEAR((sum - area).norm(), 0, 1e-12);
  EXPECT_GT(smallest, largest / 20) << "no sliver";
  std::vector<Tube> tubes = splitTubes(c);
  ASSERT_EQ(tubes.size(), 1u);
  warnLargeFaces(tubes, large);
  EXPECT_EQ(tubes[0].warnings, std::vector<std::string>{"file face 0 (70 corners) split into 106 triangles round 19 "
                                                        "added vertices: faces of more than 64 corners are "
                                                        "triangulated first"});
  // 64 corners stay one face.
  Result<CleanMesh> clean64 = cleanMesh(tubegen::makeNgon(64));
  EXPECT_TRUE(triangulateLargeFaces(clean64.value).empty());
  EXPECT_EQ(clean64.value.mesh.faceCount(), 1u);
}

// ../shared/repro/hang_ngon_5000.obj: no answer in 60 s before (a dense 5000 × 5000 operator block). Its corners
// written to 6 decimals put runs of three on one line: a triangulation of the corners alone has ears there (zero
// area, a vertex of no mass: "mass must be positive" from the solver); the rings have none.
TEST(LargeFaces, AFiveThousandGonAnswersWithinSecondsAtFullAndSixDecimals) {
  for (bool rounded : {false, true}) {
    PolyMesh m = tubegen::makeNgon(5000);
    if (rounded)
      for (Vec3& p : m.positions) p = (p * 1e6).array().round() / 1e6;
    const auto t0 = std::chrono::steady_clock::now();
    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(m).ok());
    ASSERT_TRUE(p.run().ok());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    const json stats = json::parse(p.statsJson());
    EXPECT_EQ(stats["tubes"][0]["status"], "ok") << stats["tubes"][0].value("message", "");
    EXPECT_EQ(stats["totals"]["strands"], 4000);
    const json report = json::parse(p.reportJson());
    EXPECT_EQ(report["tubes"][0]["vertices"], 5000 + 1663);
    EXPECT_EQ(report["tubes"][0]["warnings"][0],
              "file face 0 (5000 corners) split into 8324 triangles round 1663 added vertices: faces of more than 64 "
              "corners are triangulated first");
  }
}

// A straight level set across the rings of an n-gon crosses few triangles: a fan or a strip of the corners alone
// is crossed by ~n of them (~2n points a level; a groom traces ~100 levels). One open curve per level.
TEST(LargeFaces, ALevelSetCrossesFewTriangles) {
  for (int n : {65, 5000, 100000}) {
    Result<CleanMesh> clean = cleanMesh(tubegen::makeNgon(n));
    ASSERT_TRUE(clean.ok());
    ASSERT_EQ(triangulateLargeFaces(clean.value).size(), 1u);
    const PolyMesh& t = clean.value.mesh;
    size_t most = 0;
    for (double angle : {0.0, 0.3, 1.1, 2.0}) {
      Eigen::VectorXd x(Eigen::Index(t.vertexCount()));
      for (size_t v = 0; v < t.vertexCount(); ++v)
        x[Eigen::Index(v)] = std::cos(angle) * t.positions[v].x() + std::sin(angle) * t.positions[v].y();
      for (double level = -0.98; level < 0.99; level += 0.07) {
        const std::vector<Isoline> iso = traceIsolines(t, x, level);
        ASSERT_EQ(iso.size(), 1u) << n << "-gon, level " << level;
        EXPECT_FALSE(iso[0].closed);
        most = std::max(most, iso[0].points.size());
      }
    }
    EXPECT_LE(most, 400u) << n << "-gon";
  }
}

// Straight sides (a square of 400 corners, 100 on each side, in one line): every triangle has area.
TEST(LargeFaces, StraightSidesGetNoDegenerateTriangle) {
  PolyMesh m;
  std::vector<uint32_t> face;
  for (int side = 0; side < 4; ++side)
    for (int i = 0; i < 100; ++i) {
      const double s = i / 100.0;
      const Vec3 corners[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
      m.positions.push_back((1 - s) * corners[side] + s * corners[(side + 1) % 4]);
      face.push_back(uint32_t(face.size()));
    }
  m.addFace(face);
  Result<CleanMesh> clean = cleanMesh(m);
  ASSERT_TRUE(clean.ok());
  triangulateLargeFaces(clean.value);
  const PolyMesh& t = clean.value.mesh;
  for (size_t f = 0; f < t.faceCount(); ++f) EXPECT_GT(faceVectorArea(t, f).z(), 1e-5) << "triangle " << f;
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(m).ok());
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(json::parse(p.statsJson())["tubes"][0]["status"], "ok");
}

TEST(ParamsDepth, ADocumentNestedDeeperThan64IsRefusedByName) {
  auto nested = [](int depth) {
    return "{\"density\": {\"keys\": " + std::string(size_t(depth - 2), '[') + std::string(size_t(depth - 2), ']') +
           "}}";
  };
  const Result<GroomParams> deep = parseParams(nested(10000));
  EXPECT_EQ(deep.status.code, StatusCode::InvalidArgument);
  EXPECT_EQ(deep.status.message, "parameters nest deeper than 64 levels of arrays and objects");
  EXPECT_EQ(parseParams(nested(65)).status.message, deep.status.message);
  // 64 levels are read, and refused for what they are; brackets inside strings do not count.
  EXPECT_EQ(parseParams(nested(64)).status.message, "parameter \"density.keys\": each key is [x, y] with numbers");
  EXPECT_EQ(parseParams("{\"x\": \"" + std::string(100, '[') + "\"}").status.message,
            "parameter \"x\": unknown parameter");
  EXPECT_EQ(parseParams("{\"x\": \"\\\"" + std::string(100, '{') + "\"}").status.message,
            "parameter \"x\": unknown parameter");
}

namespace {

// `f` in a child process whose address space may grow by `extra` bytes: what it returned, or how it died.
std::string withAddressSpaceLimit(size_t extra, const std::function<std::string()>& f) {
  long pages = 0;
  if (FILE* statm = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(statm, "%ld", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  int fds[2];
  if (pages == 0 || pipe(fds) != 0) return "setup failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const rlim_t cap = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + extra;
    const rlimit limit{cap, cap};
    std::string out = setrlimit(RLIMIT_AS, &limit) == 0 ? f() : "setrlimit failed";
    if (write(fds[1], out.data(), out.size()) < 0) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return out;
}

}  // namespace

// ../shared/repro/crash_wasm_abort_3000_tiny_triangles.obj: the heap filled mid-groom and std::terminate came
// from a json destructor (or a raw exception escaped run()); the next stats() aborted too.
TEST(OutOfMemory, MidGroomIsACleanErrorAndTheNextStatsAndRunWork) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan reserves the address space RLIMIT_AS would cap";
#endif
  const std::string out = withAddressSpaceLimit(size_t(400) << 20, [] {
    Pipeline p;
    if (!p.loadPolyMesh(smallGroom(300)).ok()) return std::string("load failed");
    GroomParams g = fixedRings(20000, 32);  // 300 × 20,000 × 32 points: 8 GB, far past the 400 MB allowed
    g.limits.strandMemoryGB = 1000;
    if (!p.setParams(g).ok()) return std::string("setParams failed");
    const Status first = p.run();
    std::string result = std::string(toString(first.code)) + "|" + first.message.substr(0, 20) + "|";
    const json stats = json::parse(p.statsJson());
    size_t notGroomed = 0;
    for (const json& t : stats["tubes"]) notGroomed += t["status"] == "resource-limit";
    result += std::to_string(notGroomed) + "|";
    g.strands.hairsPerTube = 10;
    p.setParams(g);
    const Status second = p.run();
    result += std::string(toString(second.code)) + "|" + std::to_string(json::parse(p.statsJson())["totals"]["groomed"].get<int>());
    return result;
  });
  EXPECT_EQ(out, "resource-limit|out of memory after |300|ok|300");
}

// Found by fuzz_pipeline (tests/fuzz/regressions/pipeline/): fieldJson read a branching tube's oriented field,
// which is empty, past its end. Its values are now the normalised distance from the root, as the viewer shows.
TEST(FieldJson, ABranchingTubeListsItsRootDistance) {
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(tubegen::makeBranching(12, 8)).ok());
  ASSERT_TRUE(p.run().ok());
  ASSERT_TRUE(p.tubeStatuses()[0].ok()) << p.tubeStatuses()[0].message;
  const json field = json::parse(p.fieldJson());
  const json& t = field["tubes"][0];
  EXPECT_EQ(t["source"], "root distance");
  ASSERT_GT(t["values"].size(), 0u);
  EXPECT_EQ(t["values"].size(), t["vertices"].size());
  double lo = 1, hi = 0;
  for (const json& v : t["values"]) lo = std::min(lo, v.get<double>()), hi = std::max(hi, v.get<double>());
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

// The adversarial corpus's 100,000 pieces: refused in the time of a load, not after 100,000 field solves (56 s), and
// with isolines "auto" (N from each field) the check still waits for the rings.
TEST(StrandMemory, ManyPiecesAreRefusedBeforeTheirFields) {
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(smallGroom(600)).ok());
  ASSERT_TRUE(p.setParams(fixedRings(4000, 32)).ok());
  const Status s = p.run();
  EXPECT_EQ(s.code, StatusCode::ResourceLimit);
  EXPECT_EQ(s.message.rfind("groom needs 3.3 GB of strand buffers (600 tubes × 4,000 hairs × 32 points)", 0), 0u) << s.message;
  EXPECT_EQ(p.counters().fields, 0u);
  GroomParams automatic = fixedRings(4000, 32);
  automatic.rings.autoIsolines = true;
  ASSERT_TRUE(p.setParams(automatic).ok());
  EXPECT_EQ(p.run().code, StatusCode::ResourceLimit);
  EXPECT_EQ(p.counters().fields, 600u);
}
