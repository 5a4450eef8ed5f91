// Style and fracture inside the groom session: params, caching (a style slider never re-solves, a style change
// never rebuilds strands), determinism, buffers and debug layers.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <memory>

#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

GroomParams smallParams() {
  GroomParams p;
  p.strands.hairsPerTube = 400;
  p.rings.isolines = 16;
  p.rings.pointsPerRing = 16;
  return p;
}

std::string twoTubes() {
  tubegen::TubeSpec a;
  a.around = 16;
  a.along = 40;
  a.length = 4;
  a.radius = 0.3;
  a.tipRadius = 0.2;
  a.bend = 0.8;
  tubegen::TubeSpec b = a;
  b.origin = Vec3(2, 0, 0);
  b.bend = -0.5;
  return tubegen::toObj(tubegen::merge({tubegen::makeTube(a), tubegen::makeTube(b)}));
}

json stats(const Pipeline& p) { return json::parse(p.statsJson()); }

bool samePositions(const StrandBuffers& a, const StrandBuffers& b) {
  return a.positions.size() == b.positions.size() &&
         std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(float)) == 0;
}

GroomParams styled() {
  GroomParams p = smallParams();
  p.style.clump.count = 5;
  p.style.frizz.amplitude = 0.1;
  p.style.strays.percent = 5;
  p.style.strays.length = 0.3;
  return p;
}

// A tube, a ring tube (loops), a card and a branching piece (a strand set per tip path) in one mesh.
PolyMesh fourKindsOfTube() {
  return tubegen::merge({tubegen::makeCylinder(0.3, 3, 16, 30), tubegen::makeRingTube(tubegen::RingTubeSpec{}),
                         tubegen::makeCard(1, 3, 6, 20, 0.3), tubegen::makeBranching(12, 16)});
}

// Every style effect on: clumps, frizz and strays (of the strands' own length).
void clumpFrizzAndStrays(GroomParams& p) {
  p.style.clump.count = 6;
  p.style.frizz.amplitude = 0.2;
  p.style.strays.percent = 8;
}

}  // namespace

TEST(PipelineStyle, StyleChangesRestyleWithoutRebuildingStrandsOrTheField) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(twoTubes(), "obj").ok());
  GroomParams params = smallParams();
  params.field.mode = FieldMode::Fiedler;  // an eigen solve per tube, so the counter means something
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  const StageCounters c0 = p.counters();
  ASSERT_EQ(c0.eigenSolves, 2u);
  const StrandBuffers plain = p.buffers();

  for (int step = 0; step < 4; ++step) {
    if (step == 0) params.style.clump.count = 6;
    if (step == 1) params.style.frizz.amplitude = 0.2;
    if (step == 2) params.style.strays.percent = 10;
    if (step == 3) params.style.strays.distribution.keys = {{0, 1}, {1, 0}};
    p.setParams(params);
    ASSERT_TRUE(p.run().ok());
  }
  const StageCounters c1 = p.counters();
  EXPECT_EQ(c1.eigenSolves, c0.eigenSolves);
  EXPECT_EQ(c1.fields, c0.fields);
  EXPECT_EQ(c1.rings, c0.rings);
  EXPECT_EQ(c1.strands, c0.strands);       // styling reads the cached strands
  EXPECT_EQ(c1.buffers, c0.buffers + 4);
  EXPECT_FALSE(samePositions(plain, p.buffers()));

  // Back to no style: exactly the unstyled buffers again.
  params.style = StyleParams{};
  p.setParams(params);
  p.run();
  EXPECT_TRUE(samePositions(plain, p.buffers()));
}

TEST(PipelineStyle, StrayCountsAndFlagsInStatsAndBuffers) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(twoTubes(), "obj").ok());
  GroomParams params = styled();
  params.style.strays.percent = 2.5;  // 10 of 400 per tube
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  const json s = stats(p);
  for (const json& t : s["tubes"]) EXPECT_EQ(t["strays"], 10);
  size_t flagged = 0;
  for (uint32_t f : p.buffers().flags) flagged += (f & kStrandStray) ? 1 : 0;
  EXPECT_EQ(flagged, 20u);
  EXPECT_EQ(p.buffers().clump.size(), p.buffers().r.size());
}

TEST(PipelineStyle, StyledAndFracturedGroomsAreDeterministic) {
  const std::string obj = twoTubes();
  GroomParams params = styled();
  params.fracture.enabled = true;
  params.fracture.cells = 4;
  Pipeline a, b;
  a.loadMesh(obj, "obj");
  b.loadMesh(obj, "obj");
  a.setParams(params);
  b.setParams(params);
  ASSERT_TRUE(a.run().ok());
  ASSERT_TRUE(b.run().ok());
  EXPECT_TRUE(samePositions(a.buffers(), b.buffers()));
  EXPECT_EQ(stats(a)["checksum"], stats(b)["checksum"]);

  params.strands.seed = 2;  // a different seed moves the style's random streams too
  b.setParams(params);
  b.run();
  EXPECT_FALSE(samePositions(a.buffers(), b.buffers()));
}

TEST(PipelineStyle, FractureBuildsSubTubesWithoutAnEigenSolve) {
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(twoTubes(), "obj").ok());
  GroomParams params = smallParams();
  params.field.mode = FieldMode::Fiedler;
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  const StageCounters c0 = p.counters();

  params.fracture.enabled = true;
  params.fracture.cells = 5;
  params.fracture.tubeCells = {{1, 3}};  // tube 1 overrides the cell count
  p.setParams(params);
  ASSERT_TRUE(p.run().ok());
  const StageCounters c1 = p.counters();
  EXPECT_EQ(c1.eigenSolves, c0.eigenSolves);
  EXPECT_EQ(c1.rings, c0.rings);
  EXPECT_EQ(c1.strands, c0.strands + 2);

  const json s = stats(p);
  EXPECT_EQ(s["tubes"][0]["subTubes"], 5);
  EXPECT_EQ(s["tubes"][1]["subTubes"], 3);
  EXPECT_EQ(s["totals"]["strands"], 800);
  const StrandBuffers& b = p.buffers();
  for (size_t i = 0; i < b.flags.size(); ++i) {
    ASSERT_TRUE(b.flags[i] & kStrandSubTube);
    ASSERT_LT(b.clump[i], b.tube[i] == 0 ? 5u : 3u);
  }

  // Debug layers: one outline per cell, and every sub-tube's 16 rings of 16 points.
  const DebugLayers& d = p.debug();
  EXPECT_EQ(d.cellTube.size(), 8u);
  EXPECT_EQ(d.cellOffsets.size(), 9u);
  ASSERT_EQ(d.subTubeInfo.size(), 8u * 4);
  for (size_t k = 0; k < 8; ++k) {
    const uint32_t first = d.subTubeInfo[k * 4 + 2], count = d.subTubeInfo[k * 4 + 3];
    EXPECT_EQ(count, 16u);
    for (uint32_t r = first; r < first + count; ++r) EXPECT_EQ(d.subTubeRingOffsets[r + 1] - d.subTubeRingOffsets[r], 16u);
  }

  // Another tube's override leaves tube 0's strands cached.
  params.fracture.tubeCells = {{1, 4}};
  p.setParams(params);
  p.run();
  EXPECT_EQ(p.counters().strands, c1.strands + 1);

  // Off again: the plain strands, no sub-tubes.
  params.fracture.enabled = false;
  p.setParams(params);
  p.run();
  EXPECT_EQ(stats(p)["tubes"][0]["subTubes"], 0);
  EXPECT_TRUE(p.debug().subTubeInfo.empty());
}

// Every buffer array and every tube's expansion words, byte for byte.
static bool sameGroom(const Pipeline& a, const Pipeline& b) {
  const StrandBuffers &x = a.buffers(), &y = b.buffers();
  auto same = [](const auto& u, const auto& v) {
    return u.size() == v.size() && (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(u[0])) == 0);
  };
  bool ok = same(x.positions, y.positions) && same(x.t, y.t) && same(x.width, y.width) && same(x.r, y.r) &&
            same(x.theta, y.theta) && same(x.rootUV, y.rootUV) && same(x.color, y.color) && same(x.flags, y.flags) &&
            same(x.clump, y.clump) && same(x.tube, y.tube) && same(x.offsets, y.offsets);
  for (int id = 0; id < 2; ++id) {
    std::vector<uint32_t> wa, wb;
    a.expansionWords(id, wa);
    b.expansionWords(id, wb);
    ok = ok && !wa.empty() && same(wa, wb);
  }
  // The cells as the viewer draws them: the outlines on the pattern's section and every sub-tube's rings.
  const DebugLayers &da = a.debug(), &db = b.debug();
  return ok && same(da.cellPoints, db.cellPoints) && same(da.cellOffsets, db.cellOffsets) &&
         same(da.cellTube, db.cellTube) && same(da.subTubeRingPoints, db.subTubeRingPoints) &&
         same(da.subTubeRingOffsets, db.subTubeRingOffsets) && same(da.subTubeInfo, db.subTubeInfo);
}

// `obj` groomed with `params` by a pipeline of its own, from scratch.
static std::unique_ptr<Pipeline> freshGroom(const std::string& obj, const GroomParams& params) {
  auto p = std::make_unique<Pipeline>();
  EXPECT_TRUE(p->loadMesh(obj, "obj").ok() && p->setParams(params).ok() && p->run().ok());
  return p;
}

// The JSON patch `change` applied to `params` and run on `p`; the strand sets it rebuilt (0 if it failed).
static uint64_t restyle(Pipeline& p, GroomParams& params, const char* change) {
  Result<GroomParams> next = parseParams(change, params);
  EXPECT_TRUE(next.ok()) << change << ": " << next.status.message;
  if (!next.ok()) return 0;
  params = next.value;
  const uint64_t before = p.counters().strands;
  EXPECT_TRUE(p.setParams(params).ok() && p.run().ok()) << change;
  return p.counters().strands - before;
}

// A restyle through fracture changes ends where a fresh groom of its params starts, byte for byte, at every step;
// only the tubes whose sub-tubes a change moves are rebuilt, and none re-solves or re-rings.
TEST(PipelineStyle, FractureRestylesEqualAFreshGroomAndRebuildOnlyWhatTheyMove) {
  const std::string obj = twoTubes();
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(obj, "obj").ok());
  GroomParams params = smallParams();
  params.field.mode = FieldMode::Fiedler;
  params.style.clump.count = 3;  // a style on top: the style stage reads the fractured strands
  ASSERT_TRUE(p.setParams(params).ok());
  ASSERT_TRUE(p.run().ok());
  const StageCounters c0 = p.counters();

  struct Step {
    const char* change;
    uint64_t rebuilt;  // tubes whose strands the change rebuilds
  };
  const Step steps[] = {
      {R"({"fracture":{"enabled":true,"cells":5}})", 2},
      {R"({"fracture":{"separation":0.6}})", 2},
      {R"({"fracture":{"taper":0.4}})", 2},
      {R"({"fracture":{"tubeCells":[[1,3]]}})", 1},     // tube 1 only: tube 0 keeps its cached strands
      {R"({"fracture":{"tubeCells":[[1,7]]}})", 1},
      {R"({"fracture":{"cells":4}})", 1},                // tube 0 only: tube 1 has its own count
      {R"({"fracture":{"tubeCells":[[0,4],[1,7]]}})", 0},  // tube 0's override equals `cells`: no change
      {R"({"fracture":{"section":0.5}})", 2},
      {R"({"fracture":{"seed":9}})", 2},
      {R"({"upsample":2})", 2},
      {R"({"fracture":{"sites":[[0.5,0],[-0.3,0.4],[0,-0.6]]}})", 2},
      // New strands in the same cells (the sub-tubes are kept, not rebuilt): each tube's strands again.
      {R"({"hairsPerTube":250})", 2},
      {R"({"density":{"keys":[[0,0.3],[0.7,1],[1,1]],"interp":"smooth"}})", 2},
      {R"({"jitter":0.2,"seed":5})", 2},
      {R"({"fracture":{"separation":0.2}})", 2},  // and after them, cells that do move
      {R"({"clump":{"count":0}})", 0},
      {R"({"fracture":{"enabled":false}})", 2},
      {R"({"fracture":{"enabled":true}})", 2},
  };
  for (const Step& step : steps) {
    EXPECT_EQ(restyle(p, params, step.change), step.rebuilt) << step.change;
    EXPECT_EQ(p.counters().rings, c0.rings) << step.change;
    EXPECT_EQ(p.counters().eigenSolves, c0.eigenSolves) << step.change;
    const std::unique_ptr<Pipeline> fresh = freshGroom(obj, params);
    EXPECT_TRUE(sameGroom(p, *fresh)) << step.change;
    EXPECT_EQ(stats(p)["checksum"], stats(*fresh)["checksum"]) << step.change;
  }
}

// The kept cells are the rings' own: a new field (λ) gives new rings under the same rings key, and the fractured
// strands and cells after it are a fresh groom's; so are those after the mesh's tube is flipped.
TEST(PipelineStyle, FracturedCellsFollowNewRings) {
  const std::string obj = twoTubes();
  Pipeline p;
  ASSERT_TRUE(p.loadMesh(obj, "obj").ok());
  GroomParams params = smallParams();
  params.field.mode = FieldMode::Fiedler;
  params.fracture.enabled = true;
  params.fracture.cells = 4;
  ASSERT_TRUE(p.setParams(params).ok());
  ASSERT_TRUE(p.run().ok());
  const std::pair<const char*, uint64_t> changes[] = {
      {R"({"lambda":0.5})", 2},
      {R"({"hairsPerTube":300})", 2},
      {R"({"flip":[0]})", 1},  // tube 0's rings only
      {R"({"density":{"keys":[[0,1],[1,0.2]],"interp":"linear"}})", 2},
  };
  for (const auto& [change, rebuilt] : changes) {
    EXPECT_EQ(restyle(p, params, change), rebuilt) << change;
    EXPECT_TRUE(sameGroom(p, *freshGroom(obj, params))) << change;
  }
}

TEST(PipelineStyle, ParamsRoundTripAndRangeErrorsNameTheKey) {
  GroomParams p = styled();
  p.fracture.enabled = true;
  p.fracture.cells = 7;
  p.fracture.sites = {Vec2(0.5, 0), Vec2(-0.25, 0.5)};
  p.fracture.tubeCells = {{0, 2}, {3, 9}};
  p.style.clump.profile.interp = Ramp::Interp::Linear;
  const std::string text = paramsToJson(p);
  Result<GroomParams> back = parseParams(text);
  ASSERT_TRUE(back.ok()) << back.status.message;
  EXPECT_EQ(paramsToJson(back.value), text);

  // Partial nested objects apply over the base.
  Result<GroomParams> partial = parseParams(R"({"strays": {"percent": 3}})", p);
  ASSERT_TRUE(partial.ok());
  EXPECT_EQ(partial.value.style.strays.percent, 3);
  EXPECT_EQ(partial.value.style.strays.length, p.style.strays.length);

  const std::pair<const char*, const char*> bad[] = {
      {R"({"strays": {"percent": 101}})", "strays.percent"},
      {R"({"frizz": {"amplitud": 1}})", "frizz.amplitud"},
      {R"({"clump": {"count": 1.5}})", "clump.count"},
      {R"({"fracture": {"cells": 0}})", "fracture.cells"},
      {R"({"fracture": {"sites": [[1, 1]]}})", "fracture.sites"},
      {R"({"fracture": {"tubeCells": [[0, 300]]}})", "fracture.tubeCells"},
      {R"({"fracture": {"separation": 1}})", "fracture.separation"},
      {R"({"seed": 9007199254740993})", "seed"},
      {R"({"clump": []})", "clump"},
  };
  for (const auto& [text, key] : bad) {
    Result<GroomParams> r = parseParams(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status.message.find(key), std::string::npos) << r.status.message;
  }
}

// The points are written once, by the strands stage, and handed out as spans: the sets' own arrays with the style
// off, each set styled when read into one scratch with the style on (the core never holds a styled copy).
// Concatenated they are buffers()' positions, t and width, the stats' checksum hashes them as they are read, and
// the box spans them. Through style on, off, lengths that change t, fewer hairs and a reload, every state equals a
// fresh groom of its params, whether or not buffers() was read in between.
namespace {
struct SpanCopy {
  std::vector<float> positions, t, width;
};
// Every set's points, read in `order` (each set's three arrays right after its read), put back in buffer order.
SpanCopy readSpans(const Pipeline& p, const std::vector<size_t>& order) {
  std::vector<SpanCopy> sets(p.pointSpanCount());
  for (size_t i : order) {
    const PointSpan s = p.pointSpan(i);
    EXPECT_EQ(s.points, p.pointSpanPoints(i));
    sets[i] = {std::vector<float>(s.positions, s.positions + s.points * 3), std::vector<float>(s.t, s.t + s.points),
               std::vector<float>(s.width, s.width + s.points)};
  }
  SpanCopy all;
  for (const SpanCopy& c : sets) {
    all.positions.insert(all.positions.end(), c.positions.begin(), c.positions.end());
    all.t.insert(all.t.end(), c.t.begin(), c.t.end());
    all.width.insert(all.width.end(), c.width.begin(), c.width.end());
  }
  return all;
}
std::vector<size_t> inOrder(const Pipeline& p) {
  std::vector<size_t> order(p.pointSpanCount());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  return order;
}
}  // namespace

TEST(PipelineStyle, PointSpansAreTheBuffersPointsWithoutACopy) {
  const std::string obj = twoTubes();
  auto expectSpansAreTheBuffers = [](const Pipeline& p, const char* what) {
    SCOPED_TRACE(what);
    const SpanCopy spans = readSpans(p, inOrder(p));
    const std::string checksum = stats(p)["checksum"];  // hashed from the spans, before buffers() concatenates
    const std::array<float, 6> box = p.positionsBox();
    const StrandBuffers& b = p.buffers();
    EXPECT_EQ(p.pointSpanCount(), 2u) << "one set per tube";
    EXPECT_EQ(spans.positions, b.positions);
    EXPECT_EQ(spans.t, b.t);
    EXPECT_EQ(spans.width, b.width);
    EXPECT_EQ(spans.positions.size(), size_t(b.offsets.back()) * 3);
    char want[32];
    std::snprintf(want, sizeof want, "fnv1a32:%08x", fnv1a32(b.positions.data(), b.positions.size() * sizeof(float)));
    EXPECT_EQ(checksum, want);
    EXPECT_EQ(box, positionsBox(b.positions));
  };
  auto fresh = [&](const GroomParams& params) { return freshGroom(obj, params); };

  Pipeline p;
  ASSERT_TRUE(p.loadMesh(obj, "obj").ok() && p.setParams(smallParams()).ok() && p.run().ok());
  expectSpansAreTheBuffers(p, "style off");
  // Style off: the spans are the strands' own arrays, so the points exist once (no styled copy).
  const PointSpan off0 = p.pointSpan(0), off1 = p.pointSpan(1);
  EXPECT_EQ(p.pointSpan(0).positions, off0.positions) << "the set's own array, the same at every read";

  GroomParams stylish = styled();
  ASSERT_TRUE(p.setParams(stylish).ok() && p.run().ok());
  const PointSpan on0 = p.pointSpan(0);
  EXPECT_NE(on0.positions, off0.positions) << "styled points are not the set's own";
  EXPECT_NE(on0.t, off0.t) << "strays that change length: t styled too";
  const PointSpan on1 = p.pointSpan(1);
  if (on1.points <= on0.points) {  // the scratch grows only for a larger set
    EXPECT_EQ(on1.positions, on0.positions) << "one scratch for every styled set: no styled copy of the groom";
  }
  EXPECT_NE(on1.positions, off1.positions);
  EXPECT_TRUE(sameGroom(p, *fresh(stylish)));
  expectSpansAreTheBuffers(p, "style on, strays change length");

  stylish.style.strays.length = 0;  // t and width are the strands' again, read in place
  ASSERT_TRUE(p.setParams(stylish).ok() && p.run().ok());
  EXPECT_EQ(p.pointSpan(0).t, off0.t);
  EXPECT_EQ(p.pointSpan(1).width, off1.width);
  expectSpansAreTheBuffers(p, "style on, no length change");
  EXPECT_TRUE(sameGroom(p, *fresh(stylish)));

  // Fewer hairs without reading buffers() in between, then the style off again: the spans follow.
  GroomParams fewer = stylish;
  fewer.strands.hairsPerTube = 250;
  ASSERT_TRUE(p.setParams(fewer).ok() && p.run().ok());
  ASSERT_TRUE(p.setParams(smallParams()).ok() && p.run().ok());
  EXPECT_TRUE(sameGroom(p, *fresh(smallParams())));
  expectSpansAreTheBuffers(p, "style off again");

  // A load drops the spans (they pointed into the old tubes' strands) until the next run.
  ASSERT_TRUE(p.loadMesh(obj, "obj").ok());
  EXPECT_EQ(p.pointSpanCount(), 0u);
  EXPECT_EQ(p.pointSpan(0).points, 0u) << "past the end: empty";
  EXPECT_TRUE(p.buffers().positions.empty());
  ASSERT_TRUE(p.run().ok());
  expectSpansAreTheBuffers(p, "after a reload");
}

// Styled when read, a set's points are a function of the last run alone: read in any order, again, interleaved
// with the descriptions (which style only their explicit strands), or after a setParams that has not run yet, they
// are the points a fresh groom of the run's params holds.
TEST(PipelineStyle, StyledSpansDependOnTheRunNotOnHowTheyAreRead) {
  const std::string obj = twoTubes();
  GroomParams stylish = styled();  // clump, frizz and strays that change length
  Pipeline reference;
  ASSERT_TRUE(reference.loadMesh(obj, "obj").ok() && reference.setParams(stylish).ok() && reference.run().ok());
  const StrandBuffers& want = reference.buffers();

  Pipeline p;
  ASSERT_TRUE(p.loadMesh(obj, "obj").ok() && p.setParams(stylish).ok() && p.run().ok());
  ASSERT_EQ(p.pointSpanCount(), 2u);
  const std::vector<std::vector<size_t>> orders = {{1, 0}, {0, 0, 1, 1}, {1, 1, 0}, {0, 1}};
  for (const std::vector<size_t>& order : orders) {
    const SpanCopy got = readSpans(p, order);
    EXPECT_EQ(got.positions, want.positions) << "order of " << order.size();
    EXPECT_EQ(got.t, want.t);
    EXPECT_EQ(got.width, want.width);
  }
  // A description styles its explicit strands only; a full read of the same set after it is whole again.
  for (int tube = 0; tube < 2; ++tube) {
    std::vector<uint32_t> words, wantWords;
    p.expansionWords(tube, words);
    reference.expansionWords(tube, wantWords);
    EXPECT_EQ(words, wantWords) << "tube " << tube;
    const SpanCopy got = readSpans(p, {size_t(tube), size_t(1 - tube)});
    EXPECT_EQ(got.positions, want.positions) << "after describing tube " << tube;
  }
  // The run's style, not the params set since: nothing read changes until the next run.
  GroomParams other = stylish;
  other.style.frizz.amplitude *= 2;
  ASSERT_TRUE(p.setParams(other).ok());
  EXPECT_EQ(readSpans(p, {1, 0}).positions, want.positions);
  EXPECT_EQ(stats(p)["checksum"], stats(reference)["checksum"]);
  for (int tube = 0; tube < 2; ++tube) {  // the descriptions too: the run's style, not the params since
    std::vector<uint32_t> words, wantWords;
    p.expansionWords(tube, words);
    reference.expansionWords(tube, wantWords);
    EXPECT_EQ(words, wantWords) << "tube " << tube << " after a setParams that has not run";
  }
  ASSERT_TRUE(p.run().ok());
  EXPECT_NE(readSpans(p, inOrder(p)).positions, want.positions);
}

// The pipeline's strand sets keep no widths (a width is a function of t, StrandParams::perPointWidth): what a read
// makes is the strands stage's definition, rootWidth·taper(t) in the groom's frame, rootWidth·taper(0) along a loop
// — for tubes, a ring tube, a card, a branching piece and a fractured tube, with the style off and on (clumps,
// frizz, strays of the same length: every width is its strand's own); strays that change length have their own.
TEST(PipelineStyle, WidthsMadeWhenReadAreTheStrandsStagesDefinition) {
  const PolyMesh mesh = fourKindsOfTube();
  for (int variant = 0; variant < 4; ++variant) {
    SCOPED_TRACE("variant " + std::to_string(variant));
    GroomParams params = smallParams();
    params.strands.hairsPerTube = 300;
    params.strands.taper = Ramp{{{0.0, 1.0}, {0.4, 0.7}, {1.0, 0.15}}, Ramp::Interp::Smooth};
    if (variant == 1) params.strands.taper = Ramp{{{0.0, 1.0}, {1.0, 0.2}}, Ramp::Interp::Linear};  // vectorised
    if (variant >= 2) clumpFrizzAndStrays(params);
    if (variant == 2) params.fracture.enabled = true, params.fracture.cells = 4;
    if (variant == 3) params.style.strays.length = 0.4;  // their own t and width
    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(mesh).ok() && p.setParams(params).ok() && p.run().ok());
    const json st = stats(p);
    for (const Status& s : p.tubeStatuses()) ASSERT_TRUE(s.ok()) << s.message;
    const double rootWidth = params.strands.rootWidth / st["frame"]["scale"].get<double>();
    const StrandBuffers& b = p.buffers();
    ASSERT_EQ(b.width.size(), b.t.size());
    size_t checked = 0, periodic = 0;
    for (size_t s = 0; s + 1 < b.offsets.size(); ++s) {
      if (variant == 3 && (b.flags[s] & kStrandStray)) continue;
      const bool loop = (b.flags[s] & kStrandPeriodic) != 0;
      periodic += loop ? 1 : 0;
      for (uint32_t i = b.offsets[s]; i < b.offsets[s + 1]; ++i, ++checked) {
        const float want = float(rootWidth * params.strands.taper.eval(loop ? 0.0 : double(b.t[i])));
        ASSERT_EQ(b.width[i], want) << "strand " << s << " point " << i - b.offsets[s];
      }
    }
    EXPECT_GT(periodic, 0u) << "the ring tube's strands are loops";
    EXPECT_GT(checked, b.t.size() / 2);
    // Read through the spans one array at a time, the widths are the same.
    std::vector<float> widths;
    for (size_t i = 0; i < p.pointSpanCount(); ++i) {
      const PointSpan span = p.pointSpan(i);
      widths.insert(widths.end(), span.width, span.width + span.points);
    }
    EXPECT_EQ(widths, b.width);
  }
}

// A window of a set's strands (Pipeline::pointSpan(i, first, count): one part of a huge tube, which a pool worker
// styles and sends alone) holds exactly those strands' points, t and widths of the whole read — for tubes, a ring
// tube, a card, a branching piece (several sets) and a fractured tube, style off and on with clumps, frizz and
// strays that change length — read in parts of uneven sizes, whole reads interleaved, past the end clipped.
TEST(PipelineStyle, WindowedSpansAreTheWholeSpansStrands) {
  const PolyMesh mesh = fourKindsOfTube();
  for (int variant = 0; variant < 4; ++variant) {
    SCOPED_TRACE("variant " + std::to_string(variant));
    GroomParams params = smallParams();
    params.strands.hairsPerTube = 301;
    params.strands.taper = Ramp{{{0.0, 1.0}, {0.4, 0.7}, {1.0, 0.15}}, Ramp::Interp::Smooth};
    if (variant >= 1) clumpFrizzAndStrays(params);
    if (variant == 2) params.fracture.enabled = true, params.fracture.cells = 4;
    if (variant == 3) params.style.strays.length = 0.4;  // the strays' own t and width
    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(mesh).ok() && p.setParams(params).ok() && p.run().ok());
    Pipeline reference;
    ASSERT_TRUE(reference.loadPolyMesh(mesh).ok() && reference.setParams(params).ok() && reference.run().ok());
    const StrandBuffers& want = reference.buffers();
    ASSERT_GT(p.pointSpanCount(), 4u) << "the branching piece has a set per tip path";
    size_t point = 0, strand = 0, strays = 0;
    for (size_t i = 0; i < p.pointSpanCount(); ++i) {
      const size_t S = p.strandSpan(i).strands, P = S > 0 ? p.pointSpanPoints(i) / S : 0;
      // Uneven parts: a third, one strand, the rest and one past the end (clipped).
      const size_t cuts[] = {0, S / 3, S / 3 + 1, S + 5};
      for (int k = 0; k < 3; ++k) {
        const size_t first = std::min(cuts[k], S), count = std::min(cuts[k + 1], S) - first;
        const PointSpan w = p.pointSpan(i, first, cuts[k + 1] - cuts[k], true);
        ASSERT_EQ(w.points, count * P) << "set " << i << " part " << k;
        const size_t at = point + first * P;
        for (size_t q = 0; q < w.points; ++q) {
          ASSERT_EQ(w.t[q], want.t[at + q]) << "set " << i << " part " << k << " point " << q;
          ASSERT_EQ(w.width[q], want.width[at + q]) << "set " << i << " part " << k << " point " << q;
        }
        ASSERT_EQ(std::memcmp(w.positions, want.positions.data() + 3 * at, 3 * w.points * sizeof(float)), 0)
            << "set " << i << " part " << k;
        if (k == 1) {  // a whole read between parts, and the part again after it
          const PointSpan whole = p.pointSpan(i);
          ASSERT_EQ(std::memcmp(whole.positions, want.positions.data() + 3 * point, 3 * whole.points * sizeof(float)), 0);
          const PointSpan again = p.pointSpan(i, first, count, false);
          ASSERT_EQ(std::memcmp(again.positions, want.positions.data() + 3 * at, 3 * again.points * sizeof(float)), 0);
        }
      }
      EXPECT_EQ(p.pointSpan(i, S, 3).points, 0u) << "a window past the set is empty";
      for (size_t s = 0; s < S; ++s) strays += (want.flags[strand + s] & kStrandStray) ? 1 : 0;
      point += S * P;
      strand += S;
    }
    EXPECT_EQ(point * 3, want.positions.size());
    EXPECT_EQ(strays > 0, variant >= 1);
  }
}
