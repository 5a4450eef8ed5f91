// The compact description of a tube's strands (expansion.h, docs/method.md §12): expanding it gives the groom's
// own strands, within float rounding, for every kind of tube and style; explicit strands are exactly the core's.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "hairtubes/expansion.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

using namespace hairtubes;

namespace {

GroomParams baseParams() {
  GroomParams p;
  p.strands.hairsPerTube = 600;
  p.rings.isolines = 16;
  p.rings.pointsPerRing = 16;
  return p;
}

GroomParams styled(GroomParams p) {
  p.style.clump.count = 7;
  p.style.clump.strength = 0.6;
  p.style.frizz.amplitude = 0.15;
  p.style.strays.percent = 5;
  p.style.strays.length = 0.3;
  return p;
}

double diagonal(const PolyMesh& mesh) {
  Vec3 lo = mesh.positions[0], hi = lo;
  for (const Vec3& v : mesh.positions) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

// The binding's words of a tube (count, then each set's length and packed words) from describeExpansion, and
// Pipeline::expansionWords must be exactly these.
std::vector<uint32_t> bindingWords(const Pipeline& p, int tube) {
  std::vector<uint32_t> words;
  const std::vector<TubeExpansion> sets = p.describeExpansion(tube);
  if (sets.empty()) return words;
  words.push_back(uint32_t(sets.size()));
  for (const TubeExpansion& e : sets) {
    const size_t at = words.size();
    words.push_back(0u);
    packExpansion(e, words);
    words[at] = uint32_t(words.size() - at - 1);
  }
  return words;
}

// Every tube's Pipeline::expansionWords equal the packed describeExpansion (twice: the second from what the
// first kept).
void expectSameExpansionWords(const Pipeline& p, const std::string& what) {
  for (size_t id = 0; id < p.tubeCount() + 1; ++id) {
    const std::vector<uint32_t> want = bindingWords(p, int(id));
    for (int round = 0; round < 2; ++round) {
      std::vector<uint32_t> got{7, 7};  // replaced
      p.expansionWords(int(id), got);
      EXPECT_EQ(got, want) << what << ": tube " << id << ", round " << round;
    }
  }
}

struct Comparison {
  size_t strands = 0, explicitStrands = 0, expandable = 0, sets = 0, pieces = 0;
  double maxError = 0, maxTError = 0, maxWidthError = 0;
  bool explicitExact = true;
  size_t bytes = 0, pointBytes = 0;
};

// Groom `mesh` with `params`, expand every strand of every tube from its description, compare with the buffers.
Comparison compare(const PolyMesh& mesh, const GroomParams& params) {
  Pipeline p;
  EXPECT_TRUE(p.loadPolyMesh(mesh).ok());
  EXPECT_TRUE(p.setParams(params).ok());
  EXPECT_TRUE(p.run().ok());
  const StrandBuffers& b = p.buffers();
  Comparison c;
  size_t strandAt = 0;
  std::vector<float> pos, t, w;
  for (size_t id = 0; id < p.tubeCount(); ++id) {
    for (const TubeExpansion& e : p.describeExpansion(int(id))) {
      ++c.sets;
      c.expandable += e.pieceCount() > 0 ? 1 : 0;
      c.pieces += size_t(e.pieceCount());
      const int P = e.points;
      pos.resize(size_t(P) * 3);
      t.resize(size_t(P));
      w.resize(size_t(P));
      for (int s = 0; s < e.strands; ++s, ++strandAt) {
        const size_t at = b.offsets[strandAt];
        EXPECT_EQ(b.offsets[strandAt + 1] - at, uint32_t(P));
        expandStrand(e, s, pos.data(), t.data(), w.data());
        const bool isExplicit = e.records[size_t(s)].source == ExpansionRecord::kExplicit;
        c.explicitStrands += isExplicit ? 1 : 0;
        for (int i = 0; i < P; ++i) {
          for (int d = 0; d < 3; ++d)
            c.maxError = std::max(c.maxError, double(std::fabs(pos[size_t(i) * 3 + d] - b.positions[(at + i) * 3 + d])));
          c.maxTError = std::max(c.maxTError, double(std::fabs(t[size_t(i)] - b.t[at + i])));
          c.maxWidthError = std::max(c.maxWidthError, double(std::fabs(w[size_t(i)] - b.width[at + i])));
        }
        if (isExplicit)
          c.explicitExact = c.explicitExact &&
                            std::memcmp(pos.data(), &b.positions[at * 3], size_t(P) * 3 * sizeof(float)) == 0 &&
                            std::memcmp(t.data(), &b.t[at], size_t(P) * sizeof(float)) == 0;
      }
      c.bytes += e.bytes();
      c.pointBytes += size_t(e.strands) * P * 5 * sizeof(float);  // positions, t and width
    }
  }
  c.strands = strandAt;
  EXPECT_EQ(c.strands, b.offsets.size() - 1) << "every strand described once";
  expectSameExpansionWords(p, "compare");
  return c;
}

void expectClose(const Comparison& c, double diag, double rootWidth) {
  EXPECT_LE(c.maxError, 1e-5 * diag);
  EXPECT_LE(c.maxTError, 2e-5);
  EXPECT_LE(c.maxWidthError, 1e-4 * rootWidth);
  EXPECT_TRUE(c.explicitExact);
}

PolyMesh bentTubes() {
  tubegen::TubeSpec a;
  a.around = 16;
  a.along = 40;
  a.length = 4;
  a.radius = 0.3;
  a.tipRadius = 0.15;
  a.bend = 1.1;
  a.twist = 0.7;
  tubegen::TubeSpec b = a;
  b.origin = Vec3(2, 0, 0);
  b.bend = -0.6;
  b.flatten = 0.5;
  b.uneven = true;
  return tubegen::merge({tubegen::makeTube(a), tubegen::makeTube(b)});
}

TEST(Expansion, PlainStrandsExpandToTheCoresWithNothingExplicit) {
  const PolyMesh mesh = bentTubes();
  const GroomParams params = baseParams();
  const Comparison c = compare(mesh, params);
  EXPECT_EQ(c.sets, 2u);
  EXPECT_EQ(c.expandable, 2u);
  EXPECT_EQ(c.strands, 1200u);
  EXPECT_EQ(c.explicitStrands, 0u);
  expectClose(c, diagonal(mesh), params.strands.rootWidth);
  // A record per strand and a few per-tube arrays, against 20 bytes per point.
  EXPECT_LT(c.bytes * 5, c.pointBytes);
}

TEST(Expansion, ClumpFrizzAndStraysExpandToTheCoresStrandsAreExplicit) {
  const PolyMesh mesh = bentTubes();
  const GroomParams params = styled(baseParams());
  const Comparison c = compare(mesh, params);
  EXPECT_EQ(c.expandable, 2u);
  EXPECT_EQ(c.explicitStrands, 2u * 30u) << "5 % strays of 600 per tube, and nothing else";
  expectClose(c, diagonal(mesh), params.strands.rootWidth);
  // Frizz at 0.15 of the radius moves points by up to ~0.05 here: the comparison sees the style.
  GroomParams plain = params;
  plain.style = StyleParams{};
  Pipeline a, b;
  ASSERT_TRUE(a.loadPolyMesh(mesh).ok() && a.setParams(params).ok() && a.run().ok());
  ASSERT_TRUE(b.loadPolyMesh(mesh).ok() && b.setParams(plain).ok() && b.run().ok());
  double moved = 0;
  for (size_t k = 0; k < a.buffers().positions.size(); ++k)
    moved = std::max(moved, double(std::fabs(a.buffers().positions[k] - b.buffers().positions[k])));
  EXPECT_GT(moved, 1e3 * c.maxError);
}

TEST(Expansion, UpsampledSmoothedAndProjectedOuterStrandsAreTheirOwn) {
  const PolyMesh mesh = bentTubes();
  GroomParams params = styled(baseParams());
  params.strands.upsample = 3;
  params.strands.smoothingIterations = 3;
  params.strands.project = true;
  const Comparison c = compare(mesh, params);
  EXPECT_EQ(c.expandable, 2u);
  // 16 projected outer strands per tube, and the strays (some strays may be outer strands).
  EXPECT_GE(c.explicitStrands, 2u * 30u);
  EXPECT_LE(c.explicitStrands, 2u * (30u + 16u));
  expectClose(c, diagonal(mesh), params.strands.rootWidth);

  params.strands.project = false;  // unprojected: outer strands are ring strands exactly
  const Comparison u = compare(mesh, params);
  EXPECT_EQ(u.explicitStrands, 2u * 30u);
  expectClose(u, diagonal(mesh), params.strands.rootWidth);
}

TEST(Expansion, ClosedRingTubeStrandsExpand) {
  const PolyMesh mesh = tubegen::makeTorus(2.0, 0.4, 16, 48);
  const GroomParams params = styled(baseParams());
  const Comparison c = compare(mesh, params);
  ASSERT_EQ(c.sets, 1u);
  EXPECT_EQ(c.expandable, 1u);
  EXPECT_EQ(c.explicitStrands, 30u);
  expectClose(c, diagonal(mesh), params.strands.rootWidth);
}

TEST(Expansion, BranchingTubeExpandsPerTipPath) {
  const PolyMesh mesh = tubegen::makeSkinTree(tubegen::skinFork(true));
  const GroomParams params = styled(baseParams());
  const Comparison c = compare(mesh, params);
  EXPECT_GE(c.sets, 2u) << "one description per tip path";
  EXPECT_EQ(c.expandable, c.sets);
  expectClose(c, diagonal(mesh), params.strands.rootWidth);
}

TEST(Expansion, CardsAreExplicitAndExactFracturedTubesExpandPerCell) {
  const PolyMesh card = tubegen::makeCard(0.8, 3, 6, 30, 0.6);
  const GroomParams params = styled(baseParams());
  const Comparison c = compare(card, params);
  EXPECT_EQ(c.expandable, 0u);
  EXPECT_EQ(c.explicitStrands, c.strands);
  expectClose(c, diagonal(card), params.strands.rootWidth);

  GroomParams fractured = params;
  fractured.fracture.enabled = true;
  fractured.fracture.cells = 5;
  const PolyMesh tubes = bentTubes();
  const Comparison f = compare(tubes, fractured);
  EXPECT_EQ(f.expandable, 2u);
  EXPECT_EQ(f.pieces, 2u * 5u) << "a piece per cell: the sub-tube's ring strands and axis";
  EXPECT_EQ(f.explicitStrands, 2u * 30u) << "the strays only";
  expectClose(f, diagonal(tubes), params.strands.rootWidth);
}

TEST(Expansion, PackedWordsRoundTripAndRefuseDamage) {
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(bentTubes()).ok());
  ASSERT_TRUE(p.setParams(styled(baseParams())).ok());
  ASSERT_TRUE(p.run().ok());
  const std::vector<TubeExpansion> sets = p.describeExpansion(1);
  ASSERT_EQ(sets.size(), 1u);
  const TubeExpansion& e = sets[0];
  std::vector<uint32_t> words;
  packExpansion(e, words);
  EXPECT_EQ(words.size() * 4, size_t(kExpansionHeaderWords) * 4 + e.bytes());
  TubeExpansion back;
  ASSERT_TRUE(unpackExpansion(words.data(), words.size(), back));
  std::vector<uint32_t> again;
  packExpansion(back, again);
  EXPECT_EQ(words, again);
  std::vector<float> a(size_t(e.points) * 3), b(a.size()), t(size_t(e.points)), w(t.size());
  for (int s = 0; s < e.strands; s += 37) {
    expandStrand(e, s, a.data(), t.data(), w.data());
    expandStrand(back, s, b.data(), t.data(), w.data());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0);
  }
  EXPECT_FALSE(unpackExpansion(words.data(), words.size() - 1, back)) << "cut short";
  std::vector<uint32_t> bad = words;
  bad[0] ^= 1u;
  EXPECT_FALSE(unpackExpansion(bad.data(), bad.size(), back)) << "not a description";
  bad = words;
  bad[11] += 3;  // a section longer than the words hold
  EXPECT_FALSE(unpackExpansion(bad.data(), bad.size(), back));
  EXPECT_TRUE(p.describeExpansion(7).empty()) << "no such tube";
}

TEST(Expansion, FrizzPhaseTableIsTheUnitCircle) {
  const std::vector<float>& t = expansionPhaseTable();
  ASSERT_EQ(t.size(), size_t(kExpansionPhaseSteps) * 2);
  EXPECT_EQ(t[0], 1.0f);
  EXPECT_EQ(t[1], 0.0f);
  for (int j = 0; j < kExpansionPhaseSteps; ++j) {
    EXPECT_NEAR(t[size_t(j) * 2], std::cos(2 * M_PI * j / kExpansionPhaseSteps), 1e-7);
    EXPECT_NEAR(t[size_t(j) * 2 + 1], std::sin(2 * M_PI * j / kExpansionPhaseSteps), 1e-7);
  }
}

// --- The deferred style (Pipeline::setStyleDeferred, docs/method.md §12c) -------------------------------------------

// Two bent tubes, a card, a ring tube and a fork, apart.
PolyMesh mixedGroom() {
  auto moved = [](PolyMesh m, const Vec3& by) {
    for (Vec3& v : m.positions) v += by;
    return m;
  };
  return tubegen::merge({bentTubes(), moved(tubegen::makeCard(0.8, 3, 6, 30, 0.6), Vec3(6, 0, 0)),
                         moved(tubegen::makeTorus(2.0, 0.4, 16, 48), Vec3(0, 9, 0)),
                         moved(tubegen::makeSkinTree(tubegen::skinFork(true)), Vec3(-6, 0, 0))});
}

// Every tube's descriptions, packed, one after another.
std::vector<uint32_t> allWords(const Pipeline& p) {
  std::vector<uint32_t> words;
  for (size_t id = 0; id < p.tubeCount(); ++id)
    for (const TubeExpansion& e : p.describeExpansion(int(id))) packExpansion(e, words);
  return words;
}

std::string checksumOf(const Pipeline& p) {
  return nlohmann::json::parse(p.statsJson())["checksum"].get<std::string>();
}

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every strand buffer, bit for bit.
void expectSameBuffers(const StrandBuffers& a, const StrandBuffers& b, const std::string& what) {
  EXPECT_TRUE(sameBits(a.positions, b.positions)) << what << ": positions";
  EXPECT_TRUE(sameBits(a.t, b.t)) << what << ": t";
  EXPECT_TRUE(sameBits(a.width, b.width)) << what << ": width";
  EXPECT_TRUE(sameBits(a.flags, b.flags)) << what << ": flags";
  EXPECT_TRUE(sameBits(a.clump, b.clump)) << what << ": clump";
  EXPECT_TRUE(sameBits(a.offsets, b.offsets)) << what << ": offsets";
  EXPECT_TRUE(sameBits(a.tube, b.tube)) << what << ": tube";
  EXPECT_TRUE(sameBits(a.r, b.r) && sameBits(a.theta, b.theta)) << what << ": r, theta";
  EXPECT_TRUE(sameBits(a.rootUV, b.rootUV) && sameBits(a.color, b.color)) << what << ": rootUV, color";
}

struct DeferralCase {
  std::string name;
  GroomParams params;
};

std::vector<DeferralCase> deferralCases() {
  std::vector<DeferralCase> cases;
  GroomParams all = styled(baseParams());
  all.fracture.enabled = true;
  all.fracture.cells = 4;
  cases.push_back({"clump, frizz, strays with a length change, fracture", all});
  GroomParams sameLength = all;
  sameLength.style.strays.length = 0;
  cases.push_back({"strays of the same length", sameLength});
  GroomParams projected = styled(baseParams());
  projected.strands.upsample = 3;
  projected.strands.project = true;  // projected outer strands: their own points
  cases.push_back({"projected outer strands", projected});
  GroomParams straysOnly = baseParams();
  straysOnly.style.strays.percent = 8;
  straysOnly.strands.upsample = 2;
  straysOnly.strands.project = true;
  cases.push_back({"strays only (nothing else moves)", straysOnly});
  GroomParams frizzOnly = baseParams();
  frizzOnly.style.frizz.amplitude = 0.2;
  cases.push_back({"frizz only", frizzOnly});
  GroomParams off = baseParams();
  off.strands.upsample = 2;
  off.strands.project = true;
  cases.push_back({"style off", off});
  return cases;
}

TEST(Expansion, DeferredStyleDescribesTheSameWordsAndAFullRunAfterItIsExact) {
  const PolyMesh mesh = mixedGroom();
  for (const DeferralCase& c : deferralCases()) {
    SCOPED_TRACE(c.name);
    Pipeline full;
    ASSERT_TRUE(full.loadPolyMesh(mesh).ok() && full.setParams(c.params).ok() && full.run().ok());
    ASSERT_EQ(full.tubeCount(), 5u);
    for (const Status& st : full.tubeStatuses()) EXPECT_TRUE(st.ok()) << st.message;
    const std::vector<uint32_t> words = allWords(full);
    const std::string checksum = checksumOf(full);
    ASSERT_EQ(checksum.rfind("fnv1a32:", 0), 0u);

    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(mesh).ok() && p.setParams(c.params).ok());
    p.setStyleDeferred(true);
    ASSERT_TRUE(p.run().ok());
    const StrandBuffers& d = p.buffers();
    const StrandBuffers& f = full.buffers();
    EXPECT_EQ(allWords(p), words) << "the same description, byte for byte";
    expectSameExpansionWords(p, "deferred");
    expectSameExpansionWords(full, "full");
    EXPECT_EQ(checksumOf(p), "") << "deferred positions are not hashed";
    EXPECT_EQ(nlohmann::json::parse(p.statsJsonWithoutChecksum())["checksum"], "");
    EXPECT_TRUE(sameBits(d.flags, f.flags) && sameBits(d.clump, f.clump)) << "flags and clump as a full run's";
    EXPECT_TRUE(d.offsets.empty() && d.r.empty() && d.tube.empty() && d.rootUV.empty() && d.color.empty())
        << "the per-strand arrays are not written (a fresh pipeline's are empty)";
    ASSERT_EQ(d.positions.size(), f.positions.size());
    ASSERT_EQ(d.t.size(), f.t.size());
    // No run styles points (they are styled when read, Pipeline::pointSpan), so a deferred run costs the labels
    // only, and what a read of its points gives is exact: the full run's, explicit strands or not.
    EXPECT_TRUE(sameBits(d.positions, f.positions) && sameBits(d.t, f.t) && sameBits(d.width, f.width))
        << "read after a deferred run, the points are exact";
    size_t strandAt = 0, explicitStrands = 0;
    for (size_t id = 0; id < p.tubeCount(); ++id)
      for (const TubeExpansion& e : p.describeExpansion(int(id)))
        for (int s = 0; s < e.strands; ++s, ++strandAt)
          explicitStrands += e.records[size_t(s)].source == ExpansionRecord::kExplicit ? 1 : 0;
    EXPECT_EQ(strandAt, f.offsets.size() - 1);
    EXPECT_GT(explicitStrands, 0u) << "the card at least";
    EXPECT_LT(explicitStrands, strandAt / 2);

    // A full run after it rewrites every array (and moves every version), and equals a fresh groom.
    const uint32_t timesVersion = p.bufferVersion("t"), positionsVersion = p.bufferVersion("positions"),
                   perStrandVersion = p.bufferVersion("offsets");
    p.setStyleDeferred(false);
    ASSERT_TRUE(p.run().ok());
    EXPECT_GT(p.bufferVersion("positions"), positionsVersion);
    EXPECT_GT(p.bufferVersion("t"), timesVersion);
    EXPECT_GT(p.bufferVersion("offsets"), perStrandVersion);
    expectSameBuffers(p.buffers(), f, "full after deferred");
    EXPECT_EQ(checksumOf(p), checksum);
    EXPECT_EQ(allWords(p), words);
    // Deferred again after the full run: still the same words and labels; the checksum is withheld again; t,
    // width and the per-strand arrays are exact already, so they are neither written nor moved.
    const uint32_t exactTimes = p.bufferVersion("t"), exactPerStrand = p.bufferVersion("r");
    p.setStyleDeferred(true);
    ASSERT_TRUE(p.run().ok());
    EXPECT_EQ(allWords(p), words);
    EXPECT_EQ(checksumOf(p), "");
    EXPECT_EQ(p.bufferVersion("t"), exactTimes);
    EXPECT_EQ(p.bufferVersion("r"), exactPerStrand);
    expectSameBuffers(StrandBuffers{f.positions, p.buffers().offsets, p.buffers().tube, p.buffers().r,
                                    p.buffers().theta, p.buffers().flags, p.buffers().rootUV, p.buffers().color,
                                    p.buffers().clump, p.buffers().t, p.buffers().width},
                      f, "all but the positions after deferring again");
  }
}

TEST(Expansion, DeferredRestylesDescribeTheNewStyleAndAFullRunCatchesUp) {
  // As the page will: a full groom, then deferred restyles (frizz, clump, strays), then a full run.
  const PolyMesh mesh = mixedGroom();
  GroomParams params = styled(baseParams());
  params.fracture.enabled = true;
  params.fracture.cells = 3;
  Pipeline p;
  ASSERT_TRUE(p.loadPolyMesh(mesh).ok() && p.setParams(params).ok() && p.run().ok());
  std::vector<GroomParams> steps;
  GroomParams q = params;
  q.style.frizz.amplitude = 0.3;
  steps.push_back(q);
  q.style.clump.count = 12;
  q.style.clump.strength = 0.8;
  steps.push_back(q);
  q.style.strays.percent = 9;
  steps.push_back(q);
  q.style.strays.length = -0.4;
  steps.push_back(q);
  p.setStyleDeferred(true);
  for (size_t k = 0; k < steps.size(); ++k) {
    SCOPED_TRACE("restyle " + std::to_string(k));
    Pipeline fresh;
    ASSERT_TRUE(fresh.loadPolyMesh(mesh).ok() && fresh.setParams(steps[k]).ok() && fresh.run().ok());
    ASSERT_TRUE(p.setParams(steps[k]).ok());
    ASSERT_TRUE(p.run().ok());
    // The words hold the explicit strands' positions, t and width, read from the buffers: exact there.
    EXPECT_EQ(allWords(p), allWords(fresh));
    EXPECT_TRUE(sameBits(p.buffers().flags, fresh.buffers().flags));
    EXPECT_TRUE(sameBits(p.buffers().clump, fresh.buffers().clump));
    EXPECT_EQ(checksumOf(p), "");
    if (k + 1 == steps.size()) {
      p.setStyleDeferred(false);
      ASSERT_TRUE(p.run().ok());
      expectSameBuffers(p.buffers(), fresh.buffers(), "the full run after the restyles");
      EXPECT_EQ(checksumOf(p), checksumOf(fresh));
    }
  }
}

// The style pass's memo (StrandOutput::keep) stands in for computing the strays and clump groups again: the
// description is the same word for word, with and without it, deferred or not.
TEST(Expansion, TheStylePassMemoGivesTheSameWordsAsDescribingFromScratch) {
  RingSet rings;
  const int N = 12, n = 16;
  for (int k = 0; k < N; ++k) {
    const double a = 0.5 * M_PI * k / (N - 1);
    const Vec3 c(3 * std::cos(a) - 3, 0, 3 * std::sin(a)), tangent(-std::sin(a), 0, std::cos(a));
    const Vec3 u = Vec3::UnitY(), v = tangent.cross(u);
    Ring ring;
    for (int j = 0; j < n; ++j) {
      const double b = 2 * M_PI * j / n;
      ring.points.push_back(c + (0.6 - 0.3 * k / (N - 1)) * (std::cos(b) * u + std::sin(b) * v));
      ring.centroid += ring.points.back() / double(n);
    }
    rings.rings.push_back(ring);
    rings.medialAxis.push_back(ring.centroid);
  }
  StrandParams sp;
  sp.hairsPerTube = 500;
  sp.upsample = 2;
  sp.project = false;  // outer strands are ring strands: only strays are explicit
  const StrandSet in = buildStrands(PolyMesh{}, rings, sp, 7);
  ASSERT_TRUE(describableAsBlends(in));
  std::vector<StyleParams> styles(5);
  styles[0] = styled(baseParams()).style;
  styles[1].strays.percent = 6;                  // strays only
  styles[2].clump.count = 5;                     // clump ids, no pull
  styles[2].clump.strength = 0;
  styles[2].frizz.amplitude = 0.2;
  styles[3].clump.count = 4;                     // pull only
  // styles[4]: off
  const size_t S = size_t(in.strands), SP = S * size_t(in.pointsPerStrand);
  for (size_t k = 0; k < styles.size(); ++k) {
    for (const bool deferred : {false, true}) {
      SCOPED_TRACE("style " + std::to_string(k) + (deferred ? " deferred" : ""));
      std::vector<float> pos(SP * 3), t(SP), w(SP);
      std::vector<uint32_t> flags(S), clump(S);
      StyleMemo memo;
      memo.set = 99;  // another set's memo: cleared by the pass
      memo.strays.chosen = {1, 2, 3};
      memo.strays.chosenValid = true;
      StrandOutput out{pos.data(), t.data(), w.data(), flags.data(), clump.data()};
      out.explicitOnly = deferred;
      out.keep = &memo;
      out.set = 1;
      styleStrandsInto(in, styles[k], 11, 3, sp.rootWidth, sp.taper, out);
      EXPECT_EQ(memo.set, 1u);
      EXPECT_EQ(memo.strays.chosenValid, styles[k].active());
      EXPECT_EQ(memo.strays.chosen, chooseStrays(in, styles[k].strays, 11, 3));
      EXPECT_EQ(memo.clumps.group.size(), styles[k].clump.count > 0 ? S : 0u);
      TubeExpansion a, b;
      describeExpansion(in, styles[k], 11, 3, sp.rootWidth, sp.taper, pos.data(), t.data(), w.data(), a, &memo);
      describeExpansion(in, styles[k], 11, 3, sp.rootWidth, sp.taper, pos.data(), t.data(), w.data(), b);
      std::vector<uint32_t> wa, wb;
      packExpansion(a, wa);
      packExpansion(b, wb);
      EXPECT_EQ(wa, wb);
      // Straight into words, with the style memo or without, kept sections or none, twice: the same words.
      ExpansionMemo kept;
      for (const StyleMemo* m : {static_cast<const StyleMemo*>(&memo), static_cast<const StyleMemo*>(nullptr)})
        for (int round = 0; round < 2; ++round) {
          std::vector<uint32_t> wc{1, 2, 3};
          describeExpansionWords(in, styles[k], 11, 3, sp.rootWidth, sp.taper, pos.data(), t.data(), w.data(), wc, m,
                                 &kept, 5);
          EXPECT_EQ(std::vector<uint32_t>(wc.begin() + 3, wc.end()), wa) << "appended, round " << round;
        }
      EXPECT_EQ(a.explicitStrands.size(), memo.strays.chosen.size());
    }
  }
}

// The memo is kept across restyles and read wherever its keys match (the strays: seed, tube, distribution and
// count; the clump groups: seed, tube and count): every restyle, deferred or full, all tubes at once or one at a
// time as a worker runs them, equals a fresh pipeline's groom of its params bit for bit, and a deferred run's words
// are a full run's.
TEST(Expansion, RestylesReadTheKeptMemoAndEqualAFreshGroom) {
  const PolyMesh mesh = mixedGroom();
  GroomParams params = styled(baseParams());
  params.fracture.enabled = true;
  params.fracture.cells = 3;
  struct Step {
    const char* name;
    std::function<void(GroomParams&)> change;
  };
  const std::vector<Step> steps = {
      {"clump count", [](GroomParams& p) { p.style.clump.count = 9; }},
      {"frizz after the clump restyle", [](GroomParams& p) { p.style.frizz.amplitude = 0.25; }},
      {"clump count back", [](GroomParams& p) { p.style.clump.count = 7; }},
      {"clump count forth", [](GroomParams& p) { p.style.clump.count = 9; }},
      {"clump strength", [](GroomParams& p) { p.style.clump.strength = 0.9; }},
      {"frizz", [](GroomParams& p) { p.style.frizz.amplitude = 0.1; }},
      {"strays percent", [](GroomParams& p) { p.style.strays.percent = 8; }},
      {"strays percent back", [](GroomParams& p) { p.style.strays.percent = 5; }},
      {"stray distribution", [](GroomParams& p) { p.style.strays.distribution.keys = {{0, 1}, {1, 0.1}}; }},
      {"stray length off", [](GroomParams& p) { p.style.strays.length = 0; }},
      {"seed", [](GroomParams& p) { p.strands.seed = 5; }},
      {"hairs (strands rebuilt)", [](GroomParams& p) { p.strands.hairsPerTube = 450; }},
      // Rebuilt strands of the same count and length: only the set's tag (the strands generation) tells.
      {"ring points (strands rebuilt, the same S and P)", [](GroomParams& p) { p.rings.pointsPerRing = 20; }},
      {"frizz after the rebuild", [](GroomParams& p) { p.style.frizz.amplitude = 0.3; }},
      {"style off", [](GroomParams& p) { p.style = StyleParams{}; }},
      {"style on again", [&](GroomParams& p) { p.style = styled(baseParams()).style; }},
  };
  for (const bool oneAtATime : {false, true}) {
    SCOPED_TRACE(oneAtATime ? "one tube at a time" : "every tube at once");
    Pipeline p;
    ASSERT_TRUE(p.loadPolyMesh(mesh).ok() && p.setParams(params).ok() && p.run().ok());
    const size_t T = p.tubeCount();
    const std::vector<std::vector<int>> actives =
        oneAtATime ? std::vector<std::vector<int>>{{0}, {1}, {2}, {3}, {4}} : std::vector<std::vector<int>>{{}};
    GroomParams q = params;
    for (const Step& step : steps) {
      SCOPED_TRACE(step.name);
      step.change(q);
      ASSERT_TRUE(p.setParams(q).ok());
      Pipeline fresh;
      ASSERT_TRUE(fresh.loadPolyMesh(mesh).ok() && fresh.setParams(q).ok());
      // As the page restyles: deferred runs first (every active set), then the full ones.
      for (const bool deferred : {true, false}) {
        p.setStyleDeferred(deferred);
        for (const std::vector<int>& active : actives) {
          SCOPED_TRACE(std::string(deferred ? "deferred" : "full") + (active.empty() ? "" : ", tube " + std::to_string(active[0])));
          p.setActiveTubes(active);
          fresh.setActiveTubes(active);
          ASSERT_TRUE(p.run().ok());
          ASSERT_TRUE(fresh.run().ok());
          for (size_t id = 0; id < T; ++id) {
            std::vector<uint32_t> a, b;
            for (const TubeExpansion& e : p.describeExpansion(int(id))) packExpansion(e, a);
            for (const TubeExpansion& e : fresh.describeExpansion(int(id))) packExpansion(e, b);
            EXPECT_EQ(a, b) << "tube " << id;
            // The binding's words, written from what the sets kept across these restyles, are a fresh packing.
            std::vector<uint32_t> kept, want = bindingWords(fresh, int(id));
            p.expansionWords(int(id), kept);
            EXPECT_EQ(kept, want) << "tube " << id;
          }
          EXPECT_TRUE(sameBits(p.buffers().flags, fresh.buffers().flags));
          EXPECT_TRUE(sameBits(p.buffers().clump, fresh.buffers().clump));
          if (!deferred) {
            expectSameBuffers(p.buffers(), fresh.buffers(), step.name);
            EXPECT_EQ(checksumOf(p), checksumOf(fresh));
          }
        }
      }
    }
  }
}

}  // namespace
