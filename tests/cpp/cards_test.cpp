// Cards whose Fiedler vector is wrong (a forked tip, an irregular forked card): the harmonic
// card field between the root and tip edges (docs/method.md §5) grooms them, one open arc per level, strands on the
// card from the root edge to the tip edge; cards the Fiedler vector already serves keep it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "hairtubes/field.h"
#include "hairtubes/mesh.h"
#include "hairtubes/pipeline.h"
#include "hairtubes/rings.h"
#include "mesh_distance.h"
#include "tubegen.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

tubegen::CardSpec forked() {
  tubegen::CardSpec s;  // a 0.8 × 3 card whose tip is cut into two prongs (a 0.9 deep V notch)
  s.width = 0.8;
  s.length = 3.0;
  s.across = 8;
  s.along = 30;
  s.teeth = 1;
  s.toothDepth = 0.9;
  return s;
}

tubegen::CardSpec irregular() {
  tubegen::CardSpec s = forked();  // jittered, triangulated both ways, rows dense near the root, curled
  s.jitter = 0.6;
  s.triangles = true;
  s.unevenRows = true;
  s.bend = 0.8;
  s.seed = 7;
  return s;
}

double diagonal(const PolyMesh& m) {
  Vec3 lo = m.positions[0], hi = lo;
  for (const Vec3& q : m.positions) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return (hi - lo).norm();
}

Vec3 point(const StrandBuffers& b, uint32_t q) { return Vec3(b.positions[3 * q], b.positions[3 * q + 1], b.positions[3 * q + 2]); }

// Groom one card; `uv` false drops its UVs from the OBJ.
json groom(Pipeline& p, const PolyMesh& m, bool uv, int hairs, int upsample = 1, int smoothing = 0) {
  EXPECT_TRUE(p.loadMesh(tubegen::toObj(m, uv), "obj").ok());
  GroomParams gp;
  gp.strands.hairsPerTube = hairs;
  gp.rings.isolines = 16;
  gp.strands.upsample = upsample;
  gp.strands.smoothingIterations = smoothing;
  EXPECT_TRUE(p.setParams(gp).ok());
  EXPECT_TRUE(p.run().ok());
  return json::parse(p.statsJson());
}

// Fraction of all strand points within 1e-4 × the bounding-box diagonal of the sheet.
double onSheetFraction(const PolyMesh& m, const StrandBuffers& b) {
  const double tol = 1e-4 * diagonal(m);
  const size_t points = b.positions.size() / 3;
  size_t on = 0;
  for (size_t q = 0; q < points; ++q) on += meshdist::distanceToFannedMesh(m, point(b, uint32_t(q))) < tol;
  return points ? double(on) / double(points) : 0.0;
}

struct Field {
  Result<TubeField> field;
  Tube tube;
};

Field fieldOf(const PolyMesh& mesh) {
  Field out;
  out.tube.mesh = mesh;
  out.tube.id = 0;
  const Topology topo = analyzeTopology(mesh);
  const Operators ops = buildOperators(mesh);
  out.field = computeField(out.tube, topo, ops, FieldParams{});
  return out;
}

}  // namespace

TEST(Cards, FiedlerFailsOnTheseCards) {
  // Why the fixtures exist: the Fiedler vector's level sets split (two prongs, six teeth) near an end.
  for (const tubegen::CardSpec& s : {forked(), irregular()}) {
    const PolyMesh m = tubegen::makeShapedCard(s);
    const Field f = fieldOf(m);
    ASSERT_TRUE(f.field.ok()) << f.field.status.message;
    EXPECT_EQ(f.field.value.source, "harmonic card");
    EXPECT_EQ(f.field.value.tubeClass, TubeClass::Card);
    EXPECT_EQ(f.field.value.chosen, -1);
    ASSERT_FALSE(f.field.value.tried.empty());
    EXPECT_EQ(f.field.value.tried[0].rfind("fiedler x1: ", 0), 0u) << f.field.value.tried[0];
  }
}

TEST(Cards, PlainCardKeepsItsFiedlerField) {
  const Field f = fieldOf(tubegen::makeCard(0.6, 4.0, 6, 40, 0.8));  // build/fixtures/card.obj
  ASSERT_TRUE(f.field.ok());
  EXPECT_EQ(f.field.value.source, "fiedler x1");
  EXPECT_EQ(f.field.value.tubeClass, TubeClass::Card);
}

TEST(Cards, HarmonicCardFieldIsZeroOnTheRootAndOneOnTheTip) {
  // Flat forked card: the root edge is the z = 0 row, the tip edge the two prongs and the notch between them.
  tubegen::CardSpec s = forked();
  const PolyMesh m = tubegen::makeShapedCard(s);
  const Field f = fieldOf(m);
  ASSERT_TRUE(f.field.ok());
  TubeField o = orientField(f.field.value, Vec3::Zero(), false);
  const Eigen::VectorXd& u = o.values;
  const int row = s.across + 1;
  for (int i = 0; i <= s.across; ++i) {
    EXPECT_EQ(u[i], 0.0) << i;                    // root row
    EXPECT_EQ(u[s.along * row + i], 1.0) << i;    // tip row (prongs and notch)
  }
  // Along a side: non-decreasing root to tip, strictly between the two rows the 2 % bands take at each corner.
  for (int k = 1; k <= s.along; ++k) {
    EXPECT_GE(u[k * row], u[(k - 1) * row]) << k;
    if (k > 3 && k < s.along - 2) {
      EXPECT_GT(u[k * row], u[(k - 1) * row]) << k;
    }
  }
  // The flip override still reverses it.
  TubeField flipped = orientField(f.field.value, Vec3::Zero(), true);
  EXPECT_EQ(flipped.values[0], 1.0);
  EXPECT_NE(flipped.flipped, o.flipped);
}

TEST(Cards, EveryLevelIsOneArc) {
  for (const tubegen::CardSpec& s : {forked(), irregular()}) {
    const PolyMesh m = tubegen::makeShapedCard(s);
    const Field f = fieldOf(m);
    ASSERT_TRUE(f.field.ok());
    const TubeField o = orientField(f.field.value, Vec3::Zero(), false);
    for (int j = 1; j < 200; ++j) {
      const std::vector<Isoline> lines = traceIsolines(m, o.values, double(j) / 200.0);
      ASSERT_EQ(lines.size(), 1u) << "level " << j / 200.0;
      EXPECT_FALSE(lines[0].closed);
    }
    RingParams rp;
    rp.isolines = 24;
    const Result<RingSet> rings = buildRings(m, o, rp);
    ASSERT_TRUE(rings.ok()) << rings.status.message;
    for (const Ring& r : rings.value.rings) {
      EXPECT_TRUE(r.flat);
      EXPECT_FALSE(r.interpolated);
    }
    EXPECT_EQ(rings.value.tracedIsolines.size(), size_t(rp.isolines - 2));  // one arc per interior level
  }
}

TEST(Cards, GroomOnTheCardFromRootEdgeToTipEdge) {
  for (const tubegen::CardSpec& s : {forked(), irregular()}) {
    const PolyMesh m = tubegen::makeShapedCard(s);
    Pipeline p;
    ASSERT_TRUE(p.loadMesh(tubegen::toObj(m), "obj").ok());
    GroomParams gp;
    gp.strands.hairsPerTube = 200;
    gp.rings.isolines = 20;
    ASSERT_TRUE(p.setParams(gp).ok());
    ASSERT_TRUE(p.run().ok());
    const json st = json::parse(p.statsJson());
    ASSERT_EQ(st["tubes"].size(), 1u);
    EXPECT_EQ(st["tubes"][0]["status"], "ok");
    EXPECT_EQ(st["tubes"][0]["class"], "card");
    EXPECT_EQ(st["tubes"][0]["field"], "harmonic card");
    const StrandBuffers& b = p.buffers();
    ASSERT_EQ(b.offsets.size(), 201u);
    // Each strand starts at one edge and ends at the other: its first and last points lie on the card, next
    // to a vertex of field value < 0.1 at one end and > 0.9 at the other (the root is whichever end the
    // orientation rule picks; here the notched tip's 0.9 level is as long as the root, a tie). Every strand
    // runs the same way. The outer strands lie on the card along their whole length (the inner ones too:
    // InnerStrandsLieOnTheSheet).
    const double rowStep = s.length / double(s.along);
    const Field f = fieldOf(m);
    const TubeField o = orientField(f.field.value, Vec3::Zero(), false);
    auto valueNear = [&](const Vec3& x) {
      size_t best = 0;
      for (size_t v = 1; v < m.vertexCount(); ++v)
        if ((m.positions[v] - x).squaredNorm() < (m.positions[best] - x).squaredNorm()) best = v;
      return std::pair<double, double>(o.values[Eigen::Index(best)], (m.positions[best] - x).norm());
    };
    int forward = 0, backward = 0;
    double worstOuter = 0;
    int outer = 0;
    for (size_t k = 0; k + 1 < b.offsets.size(); ++k) {
      const uint32_t a = b.offsets[k], e = b.offsets[k + 1];
      const Vec3 first(b.positions[3 * a], b.positions[3 * a + 1], b.positions[3 * a + 2]);
      const Vec3 last(b.positions[3 * (e - 1)], b.positions[3 * (e - 1) + 1], b.positions[3 * (e - 1) + 2]);
      if (b.flags[k] & kStrandOuter) {  // outer strands lie on the card along their whole length
        ++outer;
        for (uint32_t q = a; q < e; ++q)
          worstOuter = std::max(worstOuter, meshdist::distanceToMesh(
                                                m, Vec3(b.positions[3 * q], b.positions[3 * q + 1], b.positions[3 * q + 2])));
      }
      const auto r = valueNear(first), t = valueNear(last);
      if (r.second > 2 * rowStep || t.second > 2 * rowStep) continue;
      forward += r.first < 0.1 && t.first > 0.9;
      backward += r.first > 0.9 && t.first < 0.1;
    }
    EXPECT_EQ(outer, 24);  // points per ring
    EXPECT_LT(worstOuter, 1e-3 * s.length);
    EXPECT_EQ(std::max(forward, backward), 200) << forward << " " << backward;
    EXPECT_EQ(std::min(forward, backward), 0);
  }
}

TEST(Cards, InnerStrandsLieOnTheSheet) {
  // docs/method.md §7: inner card strands sit on the arcs (before: on chords toward the centroid, off a curved
  // sheet: 8 % of the points on the V-fold and the half pipe, 94 % on the forked card, were on it).
  tubegen::CardSpec flat;  // build/fixtures/card.obj's shape: straight arcs
  flat.width = 0.6;
  flat.length = 4.0;
  flat.bend = 0.8;
  const std::vector<std::pair<const char*, tubegen::CardSpec>> cards = {
      {"v-fold", tubegen::vFoldCardSpec()}, {"half pipe", tubegen::halfPipeCardSpec()}, {"forked", forked()},
      {"irregular", irregular()}, {"flat", flat}, {"wide", tubegen::wideSheetSpec(true)}};
  for (const auto& [name, spec] : cards) {
    const PolyMesh m = tubegen::makeShapedCard(spec);
    for (const auto& [upsample, smoothing] : {std::pair<int, int>(1, 0), std::pair<int, int>(3, 4)}) {
      Pipeline p;
      const json st = groom(p, m, true, 300, upsample, smoothing);
      ASSERT_EQ(st["tubes"][0]["status"], "ok") << name;
      EXPECT_EQ(st["tubes"][0]["class"], "card") << name;
      EXPECT_EQ(p.buffers().offsets.size(), 301u) << name;
      EXPECT_EQ(onSheetFraction(m, p.buffers()), 1.0) << name << " upsample " << upsample;
    }
  }
}

TEST(Cards, InnerCardStrandsSpreadAcrossTheWidth) {
  // The arc rule keeps today's pattern across the card: on the half pipe (a semicircle of radius 1/π), inner
  // strands fill the whole arc, not a band near its middle.
  const tubegen::CardSpec spec = tubegen::halfPipeCardSpec();
  Pipeline p;
  groom(p, tubegen::makeShapedCard(spec), true, 400);
  const StrandBuffers& b = p.buffers();
  double lo = 1e9, hi = -1e9;
  for (size_t k = 24; k + 1 < b.offsets.size(); ++k) {
    const Vec3 r = point(b, b.offsets[k]);
    lo = std::min(lo, r.x());
    hi = std::max(hi, r.x());
  }
  const double R = spec.width / spec.sectionBend;
  EXPECT_LT(lo, -0.8 * R);
  EXPECT_GT(hi, 0.8 * R);
}

TEST(Cards, WideSheetHairRunsDownItsV) {
  // A bangs sheet 3 wide, 0.8 long: x1 runs across the width; with UVs the field runs from the V = 0 edge
  // (z = 0, the wider: the root) to the V = 1 edge (z = 0.8).
  for (bool irregularSheet : {false, true}) {
    const tubegen::CardSpec spec = tubegen::wideSheetSpec(irregularSheet);
    const PolyMesh m = tubegen::makeShapedCard(spec);
    Pipeline p;
    const json st = groom(p, m, true, 300);
    ASSERT_EQ(st["tubes"][0]["status"], "ok");
    EXPECT_EQ(st["tubes"][0]["field"], "harmonic card (uv)");
    const Field f = fieldOf(m);
    ASSERT_TRUE(f.field.ok());
    ASSERT_FALSE(f.field.value.tried.empty());
    EXPECT_EQ(f.field.value.tried.back(), "fiedler x1: runs across the card's V");
    const StrandBuffers& b = p.buffers();
    ASSERT_EQ(b.offsets.size(), 301u);
    for (size_t k = 0; k + 1 < b.offsets.size(); ++k) {
      EXPECT_LT(point(b, b.offsets[k]).z(), 0.02 * spec.length) << k;            // on the root edge
      EXPECT_GT(point(b, b.offsets[k + 1] - 1).z(), 0.98 * spec.length) << k;    // on the tip edge
    }
    EXPECT_EQ(onSheetFraction(m, b), 1.0);
  }
}

TEST(Cards, WideSheetRootIsTheWiderEdge) {
  // The root rule still applies to the V field: the V = 1 edge 3 wide, the V = 0 edge 2.4: the root is at z = 0.8.
  tubegen::CardSpec spec = tubegen::wideSheetSpec(false);
  std::swap(spec.width, spec.tipWidth);
  Pipeline p;
  const json st = groom(p, tubegen::makeShapedCard(spec), true, 100);
  ASSERT_EQ(st["tubes"][0]["status"], "ok");
  EXPECT_EQ(st["tubes"][0]["field"], "harmonic card (uv)");
  const StrandBuffers& b = p.buffers();
  for (size_t k = 0; k + 1 < b.offsets.size(); ++k) {
    EXPECT_GT(point(b, b.offsets[k]).z(), 0.98 * spec.length) << k;
    EXPECT_LT(point(b, b.offsets[k + 1] - 1).z(), 0.02 * spec.length) << k;
  }
}

TEST(Cards, WideSheetWithoutUVsKeepsItsFiedlerField) {
  // Without UVs nothing says which way the hair runs: x1 (along the width) is kept, strands run sideways.
  const PolyMesh m = tubegen::makeShapedCard(tubegen::wideSheetSpec(false));
  Pipeline p;
  const json st = groom(p, m, false, 50);
  ASSERT_EQ(st["tubes"][0]["status"], "ok");
  EXPECT_EQ(st["tubes"][0]["field"], "fiedler x1");
  const StrandBuffers& b = p.buffers();
  const Vec3 a = point(b, b.offsets[0]), e = point(b, b.offsets[1] - 1);
  EXPECT_GT(std::abs(e.x() - a.x()), 2.0);
}

TEST(Cards, FingeredCardIsRefusedNamingItsFingers) {
  // Six fingers of 5 … 10 rows: the harmonic card field is flat over the fingers that do not reach the tip
  // edge (or over all of them, held at 1, when their walls belong to it): refused, to be split or branched.
  const PolyMesh m = tubegen::makeShapedCard(tubegen::fingeredSheetSpec());
  for (bool uv : {true, false}) {
    Pipeline p;
    const json st = groom(p, m, uv, 50);
    ASSERT_EQ(st["tubes"].size(), 1u);
    EXPECT_EQ(st["tubes"][0]["status"], "no-valid-field");
    const std::string msg = st["tubes"][0]["message"];
    EXPECT_NE(msg.find("the card forks into "), std::string::npos) << msg;
    if (uv) {
      EXPECT_NE(msg.find("harmonic card (uv): the card forks into 6 fingers"), std::string::npos) << msg;
    }
    EXPECT_NE(msg.find("split it into one card per finger"), std::string::npos) << msg;
  }
  // Equal fingers whose walls belong to the max-V edge: held at 1, refused too.
  tubegen::CardSpec equal = tubegen::fingeredSheetSpec();
  equal.fingerStep = 0;
  Pipeline p;
  const json st = groom(p, tubegen::makeShapedCard(equal), true, 50);
  EXPECT_EQ(st["tubes"][0]["status"], "no-valid-field");
  const std::string msg = st["tubes"][0]["message"];
  EXPECT_NE(msg.find("harmonic card (uv): the card forks into 6 fingers"), std::string::npos) << msg;
}

TEST(Cards, RingsThatFailTheFirstFieldFallBackToTheNext) {
  // Game strips laid out sideways in their texture: whenever the first field's rings fail (at a level its
  // 15-level test does not sample), the tube is still groomed, from the next field, and says so.
  int failing = 0;
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    const PolyMesh m = tubegen::makeSidewaysUvStrip(seed);
    const Field f = fieldOf(m);
    ASSERT_TRUE(f.field.ok()) << seed;
    if (f.field.value.source != "harmonic card (uv)") continue;
    const Result<RingSet> rings = buildRings(m, orientField(f.field.value, Vec3::Zero(), false), RingParams{});
    if (rings.ok()) continue;
    ++failing;
    EXPECT_EQ(rings.status.code, StatusCode::UnsupportedTopology) << seed;
    Pipeline p;
    ASSERT_TRUE(p.loadMesh(tubegen::toObj(m, true), "obj").ok());
    GroomParams gp;
    gp.strands.hairsPerTube = 60;
    ASSERT_TRUE(p.setParams(gp).ok());
    ASSERT_TRUE(p.run().ok());
    const json tube = json::parse(p.statsJson())["tubes"][0];
    ASSERT_EQ(tube["status"], "ok") << seed << " " << tube.dump();
    EXPECT_EQ(tube["class"], "card") << seed;
    EXPECT_NE(tube["field"], "harmonic card (uv)") << seed;
    bool noted = false;
    for (const auto& w : tube["warnings"])
      noted = noted || w.get<std::string>().find("as the rings of the tube's first field failed (harmonic card (uv): " +
                                                 rings.status.message + ")") != std::string::npos;
    EXPECT_TRUE(noted) << seed << " " << tube["warnings"].dump();
    EXPECT_EQ(p.buffers().offsets.size(), 61u) << seed;
    EXPECT_EQ(onSheetFraction(m, p.buffers()), 1.0) << seed;
  }
  EXPECT_GE(failing, 5);  // the family does hit the case (11 of these 300 seeds when written)
}

TEST(Cards, TheFieldFallbackDependsOnTheParamsNotOnTheSession) {
  // Seed 88: the UV field's rings fail at 32 isolines. A session that groomed other rings first (with whichever
  // field served them) gives the same hair at 32 as a fresh one, and back: links and native = wasm hold.
  const PolyMesh m = tubegen::makeSidewaysUvStrip(88);
  auto groomAt = [&](Pipeline& p, int isolines) {
    GroomParams gp;
    gp.strands.hairsPerTube = 60;
    gp.rings.isolines = isolines;
    EXPECT_TRUE(p.setParams(gp).ok());
    EXPECT_TRUE(p.run().ok());
    return json::parse(p.statsJson());
  };
  Pipeline fresh;
  ASSERT_TRUE(fresh.loadMesh(tubegen::toObj(m, true), "obj").ok());
  const json at32 = groomAt(fresh, 32);
  ASSERT_EQ(at32["tubes"][0]["status"], "ok");
  ASSERT_EQ(at32["tubes"][0]["field"], "fiedler x1");
  std::set<std::string> fields;
  for (int other : {6, 8, 12, 16, 20}) {
    Pipeline freshAtOther, p;
    ASSERT_TRUE(freshAtOther.loadMesh(tubegen::toObj(m, true), "obj").ok());
    ASSERT_TRUE(p.loadMesh(tubegen::toObj(m, true), "obj").ok());
    const json a = groomAt(p, other);
    fields.insert(a["tubes"][0]["field"].get<std::string>());
    EXPECT_EQ(a["checksum"], groomAt(freshAtOther, other)["checksum"]) << other;
    EXPECT_EQ(groomAt(p, 32)["checksum"], at32["checksum"]) << other;
    EXPECT_EQ(groomAt(p, other)["checksum"], a["checksum"]) << other;
  }
  EXPECT_TRUE(fields.count("harmonic card (uv)")) << "no ring count served by the first field: the test shows little";
}
