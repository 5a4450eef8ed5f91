// The groom session end to end: caching, per-tube failures, params, root choice, buffers.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include "hairtubes/expansion.h"
#include "hairtubes/pipeline.h"
#include "hairtubes/rng.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

GroomParams smallParams() {
  GroomParams p;
  p.strands.hairsPerTube = 300;
  p.rings.isolines = 16;
  p.rings.pointsPerRing = 16;
  return p;
}

tubegen::TubeSpec simpleSpec() {
  tubegen::TubeSpec s;
  s.around = 16;
  s.along = 40;
  s.length = 4;
  s.radius = 0.3;
  s.tipRadius = 0.2;
  s.bend = 0.8;
  return s;
}

json stats(const Pipeline& p) { return json::parse(p.statsJson()); }

// Two simple tubes side by side as one OBJ; the second of the given length (simpleSpec's is 4).
std::string twoTubesObj(double secondLength = 4) {
  tubegen::TubeSpec second = simpleSpec();
  second.length = secondLength;
  second.origin = Vec3(2, 0, 0);
  return tubegen::toObj(tubegen::merge({tubegen::makeTube(simpleSpec()), tubegen::makeTube(second)}));
}

}  // namespace

TEST(Pipeline, GroomsOneOpenTube) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  ASSERT_TRUE(p.setParams(smallParams()).ok());
  ASSERT_TRUE(p.run().ok());
  const json s = stats(p);
  ASSERT_EQ(s["tubes"].size(), 1u);
  EXPECT_EQ(s["tubes"][0]["status"], "ok");
  EXPECT_EQ(s["tubes"][0]["class"], "open-both");
  EXPECT_EQ(s["tubes"][0]["field"], "harmonic");
  EXPECT_EQ(s["tubes"][0]["rings"], 16);
  EXPECT_EQ(s["totals"]["strands"], 300);
  const StrandBuffers& b = p.buffers();
  ASSERT_EQ(b.offsets.size(), 301u);
  EXPECT_EQ(b.offsets.back() * 3, b.positions.size());
  EXPECT_EQ(b.t.size(), size_t(b.offsets.back()));
  EXPECT_EQ(b.r.size(), 300u);
  EXPECT_EQ(b.rootUV.size(), 600u);
  EXPECT_EQ(b.color.size(), 900u);
  for (float x : b.positions) ASSERT_TRUE(std::isfinite(x));
  EXPECT_EQ(s["checksum"].get<std::string>().substr(0, 8), "fnv1a32:");
}

TEST(Pipeline, RestyleNeverResolvesTheField) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  GroomParams params = smallParams();
  params.field.mode = FieldMode::Fiedler;  // force an eigen solve so the counter means something
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  const StageCounters c0 = p.counters();
  EXPECT_EQ(c0.eigenSolves, 1u);
  EXPECT_EQ(c0.fields, 1u);

  params.strands.hairsPerTube = 500;  // strands only
  p.setParams(params);
  p.run();
  params.strands.density.keys = {{0, 0.2}, {1, 1}};  // the ramp: strands only
  p.setParams(params);
  p.run();
  params.strands.seed = 9;
  p.setParams(params);
  p.run();
  StageCounters c1 = p.counters();
  EXPECT_EQ(c1.eigenSolves, 1u);
  EXPECT_EQ(c1.fields, 1u);
  EXPECT_EQ(c1.operators, c0.operators);
  EXPECT_EQ(c1.rings, c0.rings);
  EXPECT_EQ(c1.strands, c0.strands + 3);
  EXPECT_EQ(stats(p)["totals"]["strands"], 500);

  params.rings.isolines = 20;  // rings and strands, not the field
  p.setParams(params);
  p.run();
  c1 = p.counters();
  EXPECT_EQ(c1.fields, 1u);
  EXPECT_EQ(c1.rings, c0.rings + 1);

  p.run();  // nothing changed: nothing recomputed
  const StageCounters c2 = p.counters();
  EXPECT_EQ(c2.strands, c1.strands);
  EXPECT_EQ(c2.buffers, c1.buffers);

  params.field.lambda = 1.0;  // operator and field
  p.setParams(params);
  p.run();
  EXPECT_EQ(p.counters().fields, 2u);
  EXPECT_EQ(p.counters().operators, c0.operators + 1);
}

TEST(Pipeline, ReloadingTheSameMeshHitsTheFieldCache) {
  Pipeline p;
  const std::string obj = tubegen::toObj(tubegen::makeTube(simpleSpec()));
  p.loadMesh(obj, "obj");
  p.setParams(smallParams());
  p.run();
  const std::string first = stats(p)["checksum"];
  p.loadMesh(obj, "obj");
  p.run();
  EXPECT_EQ(p.counters().fields, 1u);
  EXPECT_EQ(stats(p)["checksum"], first);
}

TEST(Pipeline, DeterministicAcrossSessions) {
  const std::string obj = tubegen::toObj(tubegen::makeTube(simpleSpec()));
  Pipeline a, b;
  a.loadMesh(obj, "obj");
  b.loadMesh(obj, "obj");
  a.setParams(smallParams());
  b.setParams(smallParams());
  a.run();
  b.run();
  ASSERT_EQ(a.buffers().positions.size(), b.buffers().positions.size());
  EXPECT_EQ(0, std::memcmp(a.buffers().positions.data(), b.buffers().positions.data(),
                           a.buffers().positions.size() * sizeof(float)));
}

TEST(Pipeline, BadTubesAreReportedAndTheRestGrooms) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(tubegen::badNaNObj(), "obj").ok());
  p.setParams(smallParams());
  ASSERT_TRUE(p.run().ok());
  const json s = stats(p);
  int ok = 0, nonFinite = 0;
  for (const json& t : s["tubes"]) {
    if (t["status"] == "ok") ok++;
    if (t["status"] == "non-finite") {
      nonFinite++;
      EXPECT_NE(t["message"].get<std::string>().find("tube " + std::to_string(t["id"].get<int>())),
                std::string::npos);
    }
  }
  EXPECT_GE(ok, 1);
  EXPECT_EQ(nonFinite, 1);
  EXPECT_GT(s["totals"]["strands"].get<int>(), 0);
}

// A branching tube grooms as a tree of segments (segments.h; branching_test.cpp has the details); a
// non-manifold one is split into manifold pieces, each groomed; neither disturbs the simple tube beside it.
TEST(Pipeline, BranchingGroomsAndNonManifoldIsSplitNotGuessed) {
  Pipeline p;
  // Apart from each other, so welding does not join them.
  PolyMesh branching = tubegen::makeBranching(12, 30), nonManifold = tubegen::makeNonManifold();
  for (Vec3& v : branching.positions) v += Vec3(10, 0, 0);
  for (Vec3& v : nonManifold.positions) v += Vec3(-10, 0, 0);
  PolyMesh groom = tubegen::merge({tubegen::makeTube(simpleSpec()), branching, nonManifold});
  ASSERT_TRUE(p.loadPolyMesh(groom).ok());
  p.setParams(smallParams());
  p.run();
  const json s = stats(p);
  // The three fins on one edge traverse it the same way: none pairs, each is a one-quad card (tubes 2, 3, 4).
  ASSERT_EQ(s["tubes"].size(), 5u);
  EXPECT_EQ(s["tubes"][0]["status"], "ok");
  EXPECT_EQ(s["tubes"][1]["status"], "ok") << s["tubes"][1].dump();
  EXPECT_EQ(s["tubes"][1]["class"], "branching");
  EXPECT_EQ(s["tubes"][1]["segments"]["segments"].size(), 3u);
  const std::string warning =
      "non-manifold tube 2 became 3 manifold pieces (tubes 2, 3, 4): cut 1 edge shared by more than two faces, "
      "split 2 vertices";
  for (int i = 2; i < 5; ++i) {
    EXPECT_EQ(s["tubes"][i]["id"], i);
    EXPECT_EQ(s["tubes"][i]["status"], "ok") << s["tubes"][i].dump();
    EXPECT_EQ(s["tubes"][i]["faces"], 1);
    EXPECT_EQ(s["tubes"][i]["warnings"], json::array({warning}));
  }
  EXPECT_EQ(s["totals"]["groomed"], 5);
}

TEST(Pipeline, RootIsTheWiderEndAndFlipWins) {
  tubegen::TubeSpec spec = simpleSpec();
  spec.bend = 0;
  spec.radius = 0.2;
  spec.tipRadius = 0.4;  // the file's "root" is narrower: the wider end (z = length) must be chosen
  Pipeline p;
  p.loadPolyMesh(tubegen::makeTube(spec));
  GroomParams params = smallParams();
  p.setParams(params);
  p.run();
  const StrandBuffers& b = p.buffers();
  const size_t last = b.offsets[1] - 1;
  EXPECT_GT(b.positions[2], b.positions[last * 3 + 2]);  // strand 0 starts at high z
  EXPECT_TRUE(stats(p)["tubes"][0]["flipped"].get<bool>());

  params.flipTubes = {0};
  p.setParams(params);
  p.run();
  const size_t last2 = p.buffers().offsets[1] - 1;
  EXPECT_LT(p.buffers().positions[2], p.buffers().positions[last2 * 3 + 2]);
  EXPECT_EQ(p.counters().fields, 1u);  // flipping does not re-solve
}

TEST(Pipeline, ClosedTipRootsAtTheOpenEnd) {
  tubegen::TubeSpec spec = simpleSpec();
  spec.bend = 0;
  spec.rootCap = tubegen::Cap::Dome;  // closed at z = 0 even though that end is wider
  spec.radius = 0.35;
  spec.tipRadius = 0.25;
  Pipeline p;
  p.loadPolyMesh(tubegen::makeTube(spec));
  p.setParams(smallParams());
  p.run();
  const json s = stats(p);
  ASSERT_EQ(s["tubes"][0]["status"], "ok") << s.dump();
  EXPECT_EQ(s["tubes"][0]["class"], "closed-tip");
  const StrandBuffers& b = p.buffers();
  const size_t last = b.offsets[1] - 1;
  EXPECT_GT(b.positions[2], b.positions[last * 3 + 2]);  // root at the open end (high z)
}

TEST(Pipeline, CylinderStrandsStayInside) {
  Pipeline p;
  p.loadPolyMesh(tubegen::makeCylinder(0.5, 3.0, 24, 40));
  GroomParams params = smallParams();
  params.strands.hairsPerTube = 1000;
  p.setParams(params);
  p.run();
  const StrandBuffers& b = p.buffers();
  // The polygonal cylinder's inscribed radius bounds every strand (outer ones lie on the surface).
  const double rMax = 0.5 + 1e-6;
  for (size_t i = 0; i < b.positions.size(); i += 3) {
    const double r = std::hypot(double(b.positions[i]), double(b.positions[i + 1]));
    ASSERT_LE(r, rMax);
    ASSERT_GE(b.positions[i + 2], -1e-6);
    ASSERT_LE(b.positions[i + 2], 3.0 + 1e-6);
  }
}

TEST(Params, RoundTripAndStrictness) {
  GroomParams p = smallParams();
  p.strands.density.keys = {{0, 0.5}, {0.7, 1}, {1, 0.25}};
  p.strands.density.interp = Ramp::Interp::Smooth;
  p.flipTubes = {2, 5};
  p.rings.autoIsolines = true;
  const std::string text = paramsToJson(p);
  Result<GroomParams> back = parseParams(text);
  ASSERT_TRUE(back.ok()) << back.status.message;
  EXPECT_EQ(paramsToJson(back.value), text);

  Result<GroomParams> typo = parseParams(R"({"hairPerTube": 10})");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status.message.find("hairPerTube"), std::string::npos);
  EXPECT_FALSE(parseParams(R"({"isolines": 2})").ok());
  EXPECT_FALSE(parseParams(R"({"lambda": "big"})").ok());
  EXPECT_FALSE(parseParams("not json").ok());
  EXPECT_FALSE(parseParams(R"({"density": {"keys": [[2, 1]]}})").ok());
  Result<GroomParams> partial = parseParams(R"({"hairsPerTube": 77})", p);
  ASSERT_TRUE(partial.ok());
  EXPECT_EQ(partial.value.strands.hairsPerTube, 77);
  EXPECT_EQ(partial.value.flipTubes, p.flipTubes);  // untouched keys keep the base values
}

TEST(Pipeline, MatrixMarketRowsSumToZero) {
  Pipeline p;
  p.loadPolyMesh(tubegen::makeGrid(4, 3));  // 4 × 3 quads: 5 × 4 vertices
  const std::string mtx = p.matrixMarket(false);
  ASSERT_EQ(mtx.rfind("%%MatrixMarket matrix coordinate real symmetric", 0), 0u);
  std::istringstream in(mtx);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  int rows = 0, cols = 0, nnz = 0;
  in >> rows >> cols >> nnz;
  ASSERT_EQ(rows, 20);
  std::vector<double> sums(size_t(rows), 0.0);
  for (int k = 0; k < nnz; ++k) {
    int i = 0, j = 0;
    double v = 0;
    in >> i >> j >> v;
    sums[size_t(i - 1)] += v;
    if (i != j) sums[size_t(j - 1)] += v;  // symmetric storage: the upper entry is implied
  }
  for (double s : sums) EXPECT_NEAR(s, 0.0, 1e-12);
  const json map = json::parse(p.fileVertexMapJson());
  EXPECT_EQ(map["fileToRow"].size(), 20u);
}

namespace {
void expectSameBuffers(const StrandBuffers& a, const StrandBuffers& b, const std::string& step) {
  SCOPED_TRACE(step);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.clump, b.clump);
  EXPECT_EQ(a.rootUV, b.rootUV);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.tube, b.tube);
}
}  // namespace

TEST(Pipeline, RestyleReusingBuffersMatchesAFreshGroom) {
  // Strand sets are rebuilt in place (buildStrandsInto): shrinking and growing must leave no stale values.
  const std::string obj = tubegen::toObj(tubegen::makeTube(simpleSpec()));
  Pipeline reused, fresh;
  reused.loadMesh(obj, "obj");
  fresh.loadMesh(obj, "obj");
  GroomParams params = smallParams();
  for (int hairs : {500, 120, 700, 300}) {
    params.strands.hairsPerTube = hairs;
    reused.setParams(params);
    reused.run();
  }
  fresh.setParams(params);
  fresh.run();
  ASSERT_EQ(reused.buffers().positions.size(), fresh.buffers().positions.size());
  expectSameBuffers(reused.buffers(), fresh.buffers(), "after 500, 120, 700, 300 hairs");
}


TEST(Pipeline, BuffersRewriteOnlyWhatChangedAndStillMatchAFreshGroom) {
  // rebuildBuffers skips the arrays whose inputs did not change (BufferGroup): after any sequence of restyles
  // every array must equal a fresh groom's, and the versions must say which arrays were rewritten.
  const std::string two = twoTubesObj(3);
  Pipeline reused;
  ASSERT_TRUE(reused.loadMesh(two, "obj").ok());
  GroomParams params = smallParams();
  auto version = [&](const char* name) { return reused.bufferVersion(name); };
  struct Step {
    const char* name;
    std::function<void(GroomParams&)> change;
    std::vector<int> active;
    bool positions, times, perStrand;  // which groups must be rewritten
  };
  const std::vector<Step> steps = {
      {"first groom", [](GroomParams&) {}, {}, true, true, true},
      {"frizz", [](GroomParams& p) { p.style.frizz.amplitude = 0.2; }, {}, true, false, false},
      {"clump", [](GroomParams& p) { p.style.clump.count = 5; }, {}, true, false, false},
      {"strays with length", [](GroomParams& p) { p.style.strays.percent = 10; p.style.strays.length = 0.5; }, {},
       true, true, false},
      {"stray amount", [](GroomParams& p) { p.style.strays.amount = 0.9; }, {}, true, true, false},
      {"stray length back to 0", [](GroomParams& p) { p.style.strays.length = 0; }, {}, true, true, false},
      {"same params", [](GroomParams&) {}, {}, false, false, false},
      {"geodesic layer only", [](GroomParams& p) { p.geodesic = true; }, {}, false, false, false},
      {"hairs", [](GroomParams& p) { p.strands.hairsPerTube = 220; }, {}, true, true, true},
      {"one tube active", [](GroomParams&) {}, {1}, true, true, true},
      {"style off", [](GroomParams& p) { p.style = StyleParams{}; }, {1}, true, false, false},
      {"both again", [](GroomParams&) {}, {}, true, true, true},
  };
  for (const Step& step : steps) {
    const uint32_t p0 = version("positions"), t0 = version("t"), s0 = version("r");
    step.change(params);
    ASSERT_TRUE(reused.setParams(params).ok()) << step.name;
    reused.setActiveTubes(step.active);
    ASSERT_TRUE(reused.run().ok());
    EXPECT_EQ(version("positions") != p0, step.positions) << step.name;
    EXPECT_EQ(version("flags"), version("positions")) << step.name;
    EXPECT_EQ(version("t") != t0, step.times) << step.name;
    EXPECT_EQ(version("width"), version("t")) << step.name;
    EXPECT_EQ(version("r") != s0, step.perStrand) << step.name;
    EXPECT_EQ(version("offsets"), version("r")) << step.name;
    Pipeline fresh;
    ASSERT_TRUE(fresh.loadMesh(two, "obj").ok());
    fresh.setParams(params);
    fresh.setActiveTubes(step.active);
    ASSERT_TRUE(fresh.run().ok());
    expectSameBuffers(reused.buffers(), fresh.buffers(), step.name);
  }
  EXPECT_EQ(reused.bufferVersion("no such array"), 0u);
}

// The same with deferred runs between the full ones (setStyleDeferred): a deferred run writes the positions, t
// and width of the explicit strands only and no per-strand array, and every version says so: a group moves
// exactly when its arrays were written, and the next full run writes exactly what the deferral left stale, so it
// equals a fresh groom (and a deferred run's words and labels equal a fresh full run's).
TEST(Pipeline, DeferredRunsKeepTheGroupVersionsTruthfulAndTheFullRunAfterThemExact) {
  const std::string two = twoTubesObj(3);
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(two, "obj").ok());
  GroomParams params = smallParams();
  params.style.clump.count = 4;
  params.style.frizz.amplitude = 0.1;
  params.style.strays.percent = 5;
  auto version = [&](const char* name) { return p.bufferVersion(name); };
  auto words = [](const Pipeline& q) {
    std::vector<uint32_t> w;
    for (size_t id = 0; id < q.tubeCount(); ++id)
      for (const TubeExpansion& e : q.describeExpansion(int(id))) packExpansion(e, w);
    return w;
  };
  struct Step {
    const char* name;
    bool deferred;
    std::function<void(GroomParams&)> change;
    std::vector<int> active;
    bool positions, times, perStrand;  // which groups must be written
  };
  const std::vector<Step> steps = {
      {"first groom", false, [](GroomParams&) {}, {}, true, true, true},
      {"deferred frizz (t exact: not written)", true, [](GroomParams& q) { q.style.frizz.amplitude = 0.2; }, {},
       true, false, false},
      {"full", false, [](GroomParams&) {}, {}, true, false, false},
      {"deferred strays with length", true, [](GroomParams& q) { q.style.strays.length = 0.4; }, {}, true, true,
       false},
      {"deferred, the same params", true, [](GroomParams&) {}, {}, false, false, false},
      {"deferred stray percent (other explicit strands)", true, [](GroomParams& q) { q.style.strays.percent = 9; },
       {}, true, true, false},
      {"full", false, [](GroomParams&) {}, {}, true, true, false},
      {"deferred, one tube", true, [](GroomParams&) {}, {1}, true, true, false},
      {"deferred, the other tube", true, [](GroomParams& q) { q.style.clump.count = 6; }, {0}, true, true, false},
      {"full, that tube", false, [](GroomParams&) {}, {0}, true, true, true},
      {"deferred, both", true, [](GroomParams& q) { q.style.clump.strength = 0.9; }, {}, true, true, false},
      {"full, both", false, [](GroomParams&) {}, {}, true, true, true},
      {"deferred hairs (strands rebuilt)", true, [](GroomParams& q) { q.strands.hairsPerTube = 260; }, {}, true,
       true, false},
      {"deferred style off", true, [](GroomParams& q) { q.style = StyleParams{}; }, {}, true, true, false},
      {"full style off", false, [](GroomParams&) {}, {}, true, true, true},
      // Strays of the same length again: t is the strands' own, as the last full run left it.
      {"deferred style on", true, [&](GroomParams& q) { q.style = params.style; }, {}, true, false, false},
      {"full", false, [](GroomParams&) {}, {}, true, false, false},
  };
  GroomParams q = params;
  for (const Step& step : steps) {
    SCOPED_TRACE(step.name);
    const uint32_t p0 = version("positions"), t0 = version("t"), s0 = version("r");
    step.change(q);
    ASSERT_TRUE(p.setParams(q).ok());
    p.setActiveTubes(step.active);
    p.setStyleDeferred(step.deferred);
    ASSERT_TRUE(p.run().ok());
    EXPECT_EQ(version("positions") != p0, step.positions);
    EXPECT_EQ(version("clump"), version("positions"));
    EXPECT_EQ(version("t") != t0, step.times);
    EXPECT_EQ(version("width"), version("t"));
    EXPECT_EQ(version("r") != s0, step.perStrand);
    EXPECT_EQ(version("color"), version("r"));
    Pipeline fresh;
    ASSERT_TRUE(fresh.loadMesh(two, "obj").ok());
    fresh.setParams(q);
    fresh.setActiveTubes(step.active);
    ASSERT_TRUE(fresh.run().ok());
    EXPECT_EQ(words(p), words(fresh));
    EXPECT_EQ(p.buffers().flags, fresh.buffers().flags);
    EXPECT_EQ(p.buffers().clump, fresh.buffers().clump);
    if (!step.deferred) {
      expectSameBuffers(p.buffers(), fresh.buffers(), step.name);
      EXPECT_EQ(stats(p)["checksum"], stats(fresh)["checksum"]);
    } else {
      EXPECT_EQ(stats(p)["checksum"], "");
    }
  }
}

// The debug layers are built when read, from the last run (Pipeline::debug): read late, after runs nobody read
// them after, they are the last run's; after a load, before a run, only the mesh's own (as before).
TEST(Pipeline, DebugLayersReadLateAreTheLastRuns) {
  const std::string two = twoTubesObj();
  Pipeline p, fresh;
  ASSERT_TRUE(p.loadMesh(two, "obj").ok() && fresh.loadMesh(two, "obj").ok());
  p.setParams(smallParams());
  fresh.setParams(smallParams());
  ASSERT_TRUE(p.run().ok());
  const std::vector<float> bothRings = p.debug().ringPoints;
  for (int tube : {0, 1, 0, 1}) {
    p.setActiveTubes({tube});
    ASSERT_TRUE(p.run().ok());  // nobody reads the layers in between
  }
  fresh.setActiveTubes({1});
  ASSERT_TRUE(fresh.run().ok());
  const DebugLayers& d = p.debug();
  const DebugLayers& f = fresh.debug();
  EXPECT_EQ(d.ringPoints, f.ringPoints);
  EXPECT_EQ(d.ringOffsets, f.ringOffsets);
  EXPECT_EQ(d.isolinePoints, f.isolinePoints);
  EXPECT_EQ(d.medialPoints, f.medialPoints);
  EXPECT_EQ(d.field.size(), f.field.size());
  EXPECT_NE(d.ringPoints, bothRings);
  // Unread when the next mesh comes: a load starts the layers anew (the mesh's only), whatever was pending.
  p.setActiveTubes({});
  ASSERT_TRUE(p.run().ok());
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  EXPECT_TRUE(p.debug().ringPoints.empty());
  EXPECT_TRUE(p.debug().field.empty());
  EXPECT_GT(p.debug().meshPositions.size(), 0u);
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(p.debug().ringPoints.size() * 2, bothRings.size()) << "one tube of the two";
}

// The sets' per-strand attributes are handed out set by set (strandSpan) and concatenated only when strandArrays()
// is read: the same arrays, in buffer order, span after span, for every groomed tube (here two, one fractured).
TEST(Pipeline, StrandSpansAreTheConcatenatedAttributes) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(twoTubesObj(), "obj").ok());
  GroomParams params = smallParams();
  params.fracture.enabled = true;
  params.fracture.cells = 3;
  params.fracture.tubeCells = {{1, 1}};  // tube 1 whole
  ASSERT_TRUE(p.setParams(params).ok() && p.run().ok());
  ASSERT_GE(p.pointSpanCount(), 2u);
  // The labels are read without the attributes being concatenated (strandLabels: what the binding's offsets, tube,
  // flags and clump read).
  const StrandBuffers& labels = p.strandLabels();
  EXPECT_TRUE(labels.r.empty() && labels.color.empty()) << "nothing concatenated yet";
  const std::vector<uint32_t> offsets = labels.offsets, tubes = labels.tube, flags = labels.flags, clumps = labels.clump;
  ASSERT_GT(offsets.size(), 1u);
  EXPECT_EQ(tubes.size() + 1, offsets.size());
  EXPECT_EQ(flags.size() + 1, offsets.size());
  EXPECT_EQ(clumps.size() + 1, offsets.size());
  std::vector<float> r, theta, uv, colour;
  size_t points = 0;
  for (size_t i = 0; i < p.pointSpanCount(); ++i) {
    const StrandSpan s = p.strandSpan(i);
    ASSERT_GT(s.strands, 0u);
    r.insert(r.end(), s.r, s.r + s.strands);
    theta.insert(theta.end(), s.theta, s.theta + s.strands);
    uv.insert(uv.end(), s.rootUV, s.rootUV + 2 * s.strands);
    colour.insert(colour.end(), s.color, s.color + 3 * s.strands);
    points += p.pointSpanPoints(i);
  }
  EXPECT_EQ(p.strandSpan(p.pointSpanCount()).strands, 0u) << "past the end";
  const StrandBuffers& b = p.strandArrays();
  EXPECT_EQ(b.offsets, offsets);
  EXPECT_EQ(b.tube, tubes);
  EXPECT_EQ(b.flags, flags);
  EXPECT_EQ(b.clump, clumps);
  EXPECT_EQ(b.r, r);
  EXPECT_EQ(b.theta, theta);
  EXPECT_EQ(b.rootUV, uv);
  EXPECT_EQ(b.color, colour);
  ASSERT_EQ(b.offsets.size(), r.size() + 1);
  EXPECT_EQ(b.offsets.back(), points);
  // A restyle of new strands: the concatenation follows the new sets.
  params.strands.hairsPerTube = 150;
  ASSERT_TRUE(p.setParams(params).ok() && p.run().ok());
  size_t strands = 0;
  for (size_t i = 0; i < p.pointSpanCount(); ++i) strands += p.strandSpan(i).strands;
  EXPECT_EQ(p.strandArrays().r.size(), strands);
  EXPECT_EQ(p.buffers().color.size(), 3 * strands);
}

// The mesh's display layers are built on the first debug() after a load, never by groomDebug(): a pool worker that
// does not show the mesh reads its tubes' layers and the vertex owners without holding them. Built late, they are
// the layers of the mesh loaded (not of one before), whatever was run in between.
TEST(Pipeline, MeshLayersAreBuiltOnlyWhenRead) {
  const std::string two = twoTubesObj();
  Pipeline p, fresh;
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  EXPECT_GT(p.debug().meshPositions.size(), 0u);  // the first mesh's, built
  ASSERT_TRUE(p.loadMesh(two, "obj").ok() && fresh.loadMesh(two, "obj").ok());
  p.setParams(smallParams());
  fresh.setParams(smallParams());
  EXPECT_TRUE(p.groomDebug().meshPositions.empty()) << "a load drops the last mesh's layers";
  EXPECT_FALSE(p.groomDebug().vertexTube.empty()) << "the owners come with the load";
  ASSERT_TRUE(p.run().ok());
  const DebugLayers& g = p.groomDebug();
  EXPECT_FALSE(g.field.empty());
  EXPECT_FALSE(g.ringPoints.empty());
  EXPECT_TRUE(g.meshPositions.empty() && g.meshTriangles.empty() && g.meshEdges.empty());
  const DebugLayers& fd = fresh.debug();  // built before the run here
  ASSERT_TRUE(fresh.run().ok());
  const DebugLayers& d = p.debug();  // built after it there
  ASSERT_GT(fd.meshPositions.size(), 0u);
  EXPECT_EQ(d.meshPositions, fd.meshPositions);
  EXPECT_EQ(d.meshTriangles, fd.meshTriangles);
  EXPECT_EQ(d.meshEdges, fd.meshEdges);
  EXPECT_EQ(d.vertexTube, fd.vertexTube);
  EXPECT_EQ(d.meshPositions.size(), 3 * d.vertexTube.size());
  EXPECT_EQ(d.ringPoints, fresh.debug().ringPoints);
  EXPECT_EQ(d.field.size(), fresh.debug().field.size());
}
// Read after every run, tube by tube as a worker does, the per-vertex layers are each time a fresh pipeline's for
// that tube alone: the rebuild resets only the vertices the last one wrote, so none of the other tube's survive.
TEST(Pipeline, PerVertexDebugLayersReadTubeByTubeAreAFreshPipelines) {
  const std::string two = twoTubesObj();
  GroomParams params = smallParams();
  params.geodesic = true;
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(two, "obj").ok());
  p.setParams(params);
  const auto bits = [](const std::vector<float>& v) {  // NaN-exact comparison
    std::vector<uint32_t> out(v.size());
    std::memcpy(out.data(), v.data(), v.size() * sizeof(float));
    return out;
  };
  for (std::vector<int> tubes : std::vector<std::vector<int>>{{0}, {1}, {0, 1}, {1}, {0}, {}}) {
    p.setActiveTubes(tubes);
    ASSERT_TRUE(p.run().ok());
    Pipeline fresh;
    ASSERT_TRUE(fresh.loadMesh(two, "obj").ok());
    fresh.setParams(params);
    fresh.setActiveTubes(tubes);
    ASSERT_TRUE(fresh.run().ok());
    const DebugLayers& d = p.debug();
    const DebugLayers& f = fresh.debug();
    EXPECT_EQ(bits(d.field), bits(f.field)) << tubes.size();
    EXPECT_EQ(bits(d.geodesic), bits(f.geodesic));
    EXPECT_EQ(bits(d.segment), bits(f.segment));
    size_t finite = 0;
    for (float x : d.field) finite += std::isfinite(x) ? 1 : 0;
    EXPECT_GT(finite, 0u);
    EXPECT_LT(finite, tubes.size() == 1 ? d.field.size() : d.field.size() + 1);
  }
  // Geodesic off, then on again: the layer goes and comes back whole.
  params.geodesic = false;
  p.setParams(params);
  p.setActiveTubes({0});
  ASSERT_TRUE(p.run().ok());
  EXPECT_TRUE(p.debug().geodesic.empty());
  params.geodesic = true;
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(p.debug().geodesic.size(), p.debug().field.size());
}

TEST(Pipeline, AGroomWithNoHairStillHasOneOffset) {
  // Nothing grooms (the only tube is refused): the buffers are empty but well formed, offsets = [0].
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  GroomParams params = smallParams();
  p.setParams(params);
  p.setActiveTubes({7});  // no such tube: nothing is groomed
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(p.buffers().offsets, std::vector<uint32_t>{0});
  EXPECT_TRUE(p.buffers().positions.empty());
  EXPECT_GT(p.bufferVersion("offsets"), 0u);
}

TEST(Pipeline, StatsWithoutChecksumIsTheSameRecordUnhashed) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(tubegen::toObj(tubegen::makeTube(simpleSpec())), "obj").ok());
  p.setParams(smallParams());
  ASSERT_TRUE(p.run().ok());
  json full = stats(p);
  const json quick = json::parse(p.statsJsonWithoutChecksum());
  EXPECT_EQ(quick["checksum"], "");
  EXPECT_EQ(full["checksum"].get<std::string>().rfind("fnv1a32:", 0), 0u);
  full["checksum"] = "";
  EXPECT_EQ(quick, full);
}

// The reader's warnings are the file's, not a tube's: they reach the validation report and the stats as the mesh's
// own warnings (issue 12: before, neither showed them), and go with the mesh they came from.
TEST(Pipeline, ReaderWarningsReachTheReportAndTheStats) {
  Pipeline p;
  const std::string tube = tubegen::toObj(tubegen::makeTube(simpleSpec()), false);
  ASSERT_TRUE(p.loadMesh("frobnicate 1 2 3\nxyz\n" + tube, "obj").ok());
  const json expected = {"ignored 2 lines with unknown statements (first: line 1 'frobnicate')"};
  const json report = json::parse(p.reportJson());
  EXPECT_EQ(report["warnings"], expected);
  for (const json& t : report["tubes"]) EXPECT_EQ(t["warnings"], json::array());
  p.setParams(smallParams());
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(stats(p)["warnings"], expected);
  EXPECT_EQ(json::parse(p.statsJsonWithoutChecksum())["warnings"], expected);
  // A file that fails to parse keeps the previous mesh, and its warnings; a clean one has none.
  EXPECT_FALSE(p.loadMesh("v 0 0 x\n", "obj").ok());
  EXPECT_EQ(json::parse(p.reportJson())["warnings"], expected);
  ASSERT_TRUE(p.loadMesh(tube, "obj").ok());
  EXPECT_EQ(json::parse(p.reportJson())["warnings"], json::array());
  ASSERT_TRUE(p.run().ok());
  EXPECT_EQ(stats(p)["warnings"], json::array());
  EXPECT_EQ(json::parse(Pipeline().reportJson())["warnings"], json::array());
}

// The box the app's workers send with each tube: the least and greatest of each axis, a NaN coordinate left out of
// its axis (as web/core/positionsBox.ts boxOf leaves it out), a trailing partial point ignored, no points +inf … -inf.
TEST(Pipeline, PositionsBoxIsEachAxisLeastAndGreatestNaNLeftOut) {
  hairtubes::Rng rng(5);
  std::vector<float> xyz(3 * 5000 + 2);
  for (float& v : xyz) v = float(rng.uniform(-40, 40));
  xyz[3 * 17 + 1] = std::nanf("");
  xyz[3 * 400] = std::numeric_limits<float>::quiet_NaN();
  xyz[3 * 4999 + 2] = 1e30f;  // the greatest z
  xyz[3 * 5000] = -1e30f;     // part of no point
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < 5000; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = xyz[3 * i + size_t(c)];
      if (std::isnan(v)) continue;
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
    }
  const std::array<float, 6> box = hairtubes::positionsBox(xyz);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(box[size_t(c)], lo[c]) << c;
    EXPECT_EQ(box[size_t(c) + 3], hi[c]) << c;
  }
  EXPECT_EQ(box[5], 1e30f);
  const std::array<float, 6> none = hairtubes::positionsBox({});
  EXPECT_EQ(none[0], INFINITY);
  EXPECT_EQ(none[3], -INFINITY);
  const std::array<float, 6> nan = hairtubes::positionsBox({std::nanf(""), 1, 2});
  EXPECT_EQ(nan[0], INFINITY);
  EXPECT_EQ(nan[3], -INFINITY);
  EXPECT_EQ(nan[1], 1);
  EXPECT_EQ(nan[5], 2);
}

// The box is taken four points at a time on lanes (records.cpp): bit for bit the box of the points in order, the
// sign of a zero bound included (the first zero of its axis), for every point count around the lanes' block, with
// NaNs, infinities and zeros of both signs mixed in.
TEST(Pipeline, PositionsBoxOnLanesIsTheBoxOfThePointsInOrder) {
  auto inOrder = [](const std::vector<float>& xyz) {
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i + 3 <= xyz.size(); i += 3)
      for (int c = 0; c < 3; ++c) {
        const float v = xyz[i + size_t(c)];
        lo[c] = v < lo[c] ? v : lo[c];
        hi[c] = v > hi[c] ? v : hi[c];
      }
    return std::array<float, 6>{lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
  };
  hairtubes::Rng rng(11);
  const float specials[] = {0.0f, -0.0f, std::nanf(""), INFINITY, -INFINITY, 1e-40f, -1e-40f};
  int zeroBounds = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const size_t points = size_t(trial % 40) + (trial % 7 == 0 ? 1000 : 0);
    std::vector<float> xyz(points * 3 + size_t(trial % 3));
    // Some trials keep every coordinate of an axis ≥ 0 or ≤ 0 with zeros of both signs: zero bounds.
    const int signedAxis = trial % 4;  // 3: none
    for (size_t i = 0; i < xyz.size(); ++i) {
      const double u = rng.uniform();
      float v = u < 0.15 ? specials[size_t(rng.uniform() * 7) % 7] : float(rng.uniform(-3, 3));
      if (int(i % 3) == signedAxis) v = (trial & 4) ? std::fabs(v) : -std::fabs(v);
      if (int(i % 3) == signedAxis && u < 0.3) v = rng.uniform() < 0.5 ? 0.0f : -0.0f;
      xyz[i] = v;
    }
    const std::array<float, 6> want = inOrder(xyz), got = hairtubes::positionsBox(xyz);
    EXPECT_EQ(std::memcmp(want.data(), got.data(), sizeof want), 0) << "trial " << trial << ", " << points << " points";
    for (float b : want) zeroBounds += b == 0 ? 1 : 0;
  }
  EXPECT_GT(zeroBounds, 50) << "zero bounds were exercised";
}
