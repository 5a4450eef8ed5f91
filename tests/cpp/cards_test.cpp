// Cards whose Fiedler vector is wrong (a forked tip, an irregular forked card): the harmonic
// card field between the root and tip edges (docs/method.md §5) grooms them, one open arc per level, strands on the
// card from the root edge to the tip edge; cards the Fiedler vector already serves keep it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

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
    // runs the same way. Inner strands of the notch's V-shaped arcs cut its chord (left for later): not
    // asserted on the surface; the outer strands are, along their whole length.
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
