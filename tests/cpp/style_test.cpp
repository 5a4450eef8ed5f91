// Style stage: clumping, frizz, strays (docs/method.md §9), and the deterministic elementary functions it relies on.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "hairtubes/detmath.h"
#include "hairtubes/rng.h"
#include "hairtubes/strands.h"
#include "hairtubes/style.h"

using namespace hairtubes;

namespace {

const double kPi = 3.14159265358979323846;
const Ramp kTaper{{{0.0, 1.0}, {1.0, 0.2}}, Ramp::Interp::Linear};  // StrandParams' default
const Ramp kOne{{{0.0, 1.0}, {1.0, 1.0}}, Ramp::Interp::Linear};
constexpr double kRootWidth = 0.01;

// S straight strands along z on a cylinder of radius R (axis = the z axis, axisRadius = R): strand s at a seeded
// (r, θ), r = √u (uniform in the disc) unless `uniformR` (r = u); every tenth strand is an outer one (r = 1)
// unless `uniformR`.
StrandSet cylinderSet(int S, int P, double R, double L, uint64_t seed = 3, bool uniformR = false) {
  StrandSet s;
  s.strands = S;
  s.pointsPerStrand = P;
  s.positions.resize(size_t(S) * P * 3);
  s.t.resize(size_t(S) * P);
  s.width.resize(size_t(S) * P);
  s.r.resize(size_t(S));
  s.theta.resize(size_t(S));
  s.flags.assign(size_t(S), 0);
  s.rootUV.assign(size_t(S) * 2, 0.0f);
  s.color.assign(size_t(S) * 3, 1.0f);
  s.clump.assign(size_t(S), 0);
  s.axis.resize(size_t(P) * 3);
  s.axisRadius.assign(size_t(P), float(R));
  Rng rng(seed);
  for (int i = 0; i < P; ++i) {
    s.axis[size_t(i) * 3] = 0;
    s.axis[size_t(i) * 3 + 1] = 0;
    s.axis[size_t(i) * 3 + 2] = float(L * i / (P - 1));
  }
  for (int k = 0; k < S; ++k) {
    const double u = rng.uniform();
    const bool outer = !uniformR && k % 10 == 0;
    const double r = outer ? 1.0 : (uniformR ? u : std::sqrt(u));
    const double theta = 2 * kPi * rng.uniform();
    s.r[size_t(k)] = float(r);
    s.theta[size_t(k)] = float(theta);
    s.flags[size_t(k)] = outer ? kStrandOuter : 0u;
    for (int i = 0; i < P; ++i) {
      float* p = &s.positions[(size_t(k) * P + i) * 3];
      p[0] = float(R * r * std::cos(theta));
      p[1] = float(R * r * std::sin(theta));
      p[2] = float(L * i / (P - 1));
      s.t[size_t(k) * P + i] = float(double(i) / (P - 1));
      s.width[size_t(k) * P + i] = float(kRootWidth * kTaper.eval(double(i) / (P - 1)));
    }
  }
  return s;
}

// Hand-made rings along a quarter circle of radius 3 in the xz plane, each a circle of radius 0.4 (0.6 → 0.3
// along the tube) perpendicular to the arc, built into strands by buildStrands.
StrandSet builtBentSet(int hairs, int upsample = 2) {
  RingSet rs;
  const int N = 12, n = 16;
  for (int k = 0; k < N; ++k) {
    const double a = 0.5 * kPi * k / (N - 1);
    const Vec3 c(3 * std::cos(a) - 3, 0, 3 * std::sin(a));
    const Vec3 tangent(-std::sin(a), 0, std::cos(a));
    const Vec3 u = Vec3::UnitY(), v = tangent.cross(u);
    const double rad = 0.6 - 0.3 * k / (N - 1);
    Ring ring;
    for (int j = 0; j < n; ++j) {
      const double b = 2 * kPi * j / n;
      ring.points.push_back(c + rad * (std::cos(b) * u + std::sin(b) * v));
      ring.centroid += ring.points.back() / double(n);
    }
    rs.rings.push_back(ring);
    rs.medialAxis.push_back(ring.centroid);
  }
  StrandParams p;
  p.hairsPerTube = hairs;
  p.upsample = upsample;
  p.project = false;
  p.rootWidth = kRootWidth;
  p.taper = kTaper;
  return buildStrands(PolyMesh{}, rs, p, 7);
}

Vec3 pt(const StrandSet& s, int strand, int i) {
  const float* p = &s.positions[(size_t(strand) * s.pointsPerStrand + i) * 3];
  return Vec3(p[0], p[1], p[2]);
}
Vec3 axisPt(const StrandSet& s, int i) {
  return Vec3(s.axis[size_t(i) * 3], s.axis[size_t(i) * 3 + 1], s.axis[size_t(i) * 3 + 2]);
}
// The axis tangent by differences, as the style stage takes it.
Vec3 axisTangent(const StrandSet& s, int i) {
  const int P = s.pointsPerStrand;
  return (axisPt(s, std::min(i + 1, P - 1)) - axisPt(s, std::max(i - 1, 0))).normalized();
}
double arcLength(const StrandSet& s, int strand) {
  double len = 0;
  for (int i = 1; i < s.pointsPerStrand; ++i) len += (pt(s, strand, i) - pt(s, strand, i - 1)).norm();
  return len;
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool sameOutput(const StrandSet& a, const StrandSet& b) {
  return sameBytes(a.positions, b.positions) && sameBytes(a.t, b.t) && sameBytes(a.width, b.width) &&
         sameBytes(a.flags, b.flags) && sameBytes(a.clump, b.clump);
}

StrandSet style(const StrandSet& in, const StyleParams& p, uint64_t seed = 11, int tube = 2) {
  return styleStrands(in, p, seed, tube, kRootWidth, kTaper);
}

StyleParams frizzOnly(double amplitude, double frequency = 6) {
  StyleParams p;
  p.frizz.amplitude = amplitude;
  p.frizz.frequency = frequency;
  return p;
}

StyleParams straysOnly(double percent, double amount = 0.6, double noise = 0.3, double length = 0) {
  StyleParams p;
  p.strays.percent = percent;
  p.strays.amount = amount;
  p.strays.noise = noise;
  p.strays.length = length;
  return p;
}

}  // namespace

// --- deterministic elementary functions -----------------------------------------------------------------------

TEST(DetMath, SinCosMatchStd) {
  Rng rng(5);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    const double x = rng.uniform(-100.0, 100.0);
    worst = std::max({worst, std::fabs(det::sin(x) - std::sin(x)), std::fabs(det::cos(x) - std::cos(x))});
  }
  EXPECT_LE(worst, 1e-15);
  EXPECT_EQ(det::sin(0.0), 0.0);
  EXPECT_EQ(det::cos(0.0), 1.0);
  EXPECT_TRUE(std::isnan(det::sin(std::numeric_limits<double>::infinity())));
}

TEST(DetMath, SinSquaredPlusCosSquaredIsOne) {
  Rng rng(6);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    double s, c;
    det::sincos(rng.uniform(-100.0, 100.0), s, c);
    worst = std::max(worst, std::fabs(s * s + c * c - 1.0));
  }
  EXPECT_LE(worst, 1e-15);
}

TEST(DetMath, LogMatchesStd) {
  Rng rng(7);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {  // log-uniform over 1e-300..1e300
    const double x = std::pow(10.0, rng.uniform(-300.0, 300.0));
    const double ref = std::log(x);
    worst = std::max(worst, std::fabs(det::log(x) - ref) / std::fabs(ref));
  }
  EXPECT_LE(worst, 4e-16);
  // In [0.5, 2], where log crosses zero, the error is a little larger: up to 4.4e-16 relative (3 ulp of results
  // just under 0.25) over 2M points; 5e-16 here.
  double worstNear1 = 0;
  for (int k = 0; k < 100000; ++k) {
    const double x = rng.uniform(0.5, 2.0);
    const double ref = std::log(x);
    if (ref == 0) continue;
    worstNear1 = std::max(worstNear1, std::fabs(det::log(x) - ref) / std::fabs(ref));
  }
  EXPECT_LE(worstNear1, 5e-16);
  EXPECT_EQ(det::log(1.0), 0.0);
  EXPECT_EQ(det::log(0.0), -HUGE_VAL);
  EXPECT_TRUE(std::isnan(det::log(-1.0)));
}

// --- the stage as a whole ------------------------------------------------------------------------------------

TEST(Style, InactiveIsAByteIdenticalCopy) {
  const StrandSet in = cylinderSet(300, 17, 0.5, 2.0);
  StyleParams p;
  p.clump.strength = 1;      // settings of effects that are off do not matter
  p.frizz.frequency = 3;
  p.strays.amount = 2;
  ASSERT_FALSE(p.active());
  EXPECT_TRUE(sameOutput(style(in, p), in));
}

TEST(Style, SameInputsGiveIdenticalBytes) {
  const StrandSet in = builtBentSet(600);
  StyleParams p = straysOnly(10, 0.6, 0.5, 0.3);
  p.clump.count = 9;
  p.frizz.amplitude = 0.4;
  const StrandSet a = style(in, p), b = style(in, p);
  EXPECT_TRUE(sameOutput(a, b));
  EXPECT_FALSE(sameBytes(a.positions, in.positions));
}

// Runs of non-stray strands are styled four, two or one at a time (styleDirectQuad, styleDirectPair, styleDirect),
// split wherever a stray falls: a strand's floats must not depend on which. The strays of one percentage break the
// runs elsewhere than another's, so every strand that is a stray in neither has the same bytes in both, with and
// without clumping, at three frizz frequencies.
TEST(Style, AStrandsFloatsDoNotDependOnHowItsRunIsGrouped) {
  const StrandSet in = builtBentSet(611);  // odd: runs of every length end the set
  const int P = in.pointsPerStrand;
  for (int clumps : {0, 7}) {
    for (double frequency : {1.0, 2.0, 6.0}) {
      StyleParams a = straysOnly(0.4);
      a.clump.count = clumps;
      a.frizz.amplitude = 0.3;
      a.frizz.frequency = frequency;
      StyleParams b = a;
      b.strays.percent = 9;
      const StrandSet oa = style(in, a), ob = style(in, b);
      int compared = 0;
      for (int st = 0; st < in.strands; ++st) {
        if ((oa.flags[size_t(st)] | ob.flags[size_t(st)]) & kStrandStray) continue;
        ++compared;
        EXPECT_EQ(std::memcmp(&oa.positions[size_t(st) * P * 3], &ob.positions[size_t(st) * P * 3], size_t(P) * 3 * sizeof(float)), 0)
            << "strand " << st << ", clumps " << clumps << ", frequency " << frequency;
      }
      EXPECT_GT(compared, in.strands / 2);
    }
  }
}

TEST(Style, DifferentSeedGivesDifferentOutput) {
  const StrandSet in = builtBentSet(600);
  StyleParams p = straysOnly(10);
  p.clump.count = 9;
  p.frizz.amplitude = 0.4;
  EXPECT_FALSE(sameBytes(style(in, p, 11).positions, style(in, p, 12).positions));
  // The tube id selects streams too.
  EXPECT_FALSE(sameBytes(style(in, p, 11, 2).positions, style(in, p, 11, 3).positions));
}

TEST(Style, InconsistentOrEmptyInputIsCopiedUnstyled) {
  StyleParams p = straysOnly(50);
  p.frizz.amplitude = 0.5;
  StrandSet bad = cylinderSet(20, 5, 0.5, 1.0);
  bad.t.pop_back();  // sizes disagree
  const StrandSet out = style(bad, p);
  EXPECT_TRUE(sameBytes(out.positions, bad.positions));
  EXPECT_TRUE(sameBytes(out.flags, bad.flags));
  EXPECT_EQ(style(StrandSet{}, p).strands, 0);
  // Into arrays: sized from strands × points, missing input zero-filled, nothing past the end written.
  std::vector<float> pos(20 * 5 * 3 + 1, -7.0f), t(20 * 5 + 1, -7.0f), w(20 * 5 + 1, -7.0f);
  std::vector<uint32_t> fl(21, 9), cl(21, 9);
  styleStrandsInto(bad, p, 1, 0, kRootWidth, kTaper, StrandOutput{pos.data(), t.data(), w.data(), fl.data(), cl.data()});
  EXPECT_EQ(t[20 * 5 - 1], 0.0f);
  EXPECT_EQ(t[20 * 5], -7.0f);
  EXPECT_EQ(pos.back(), -7.0f);
  EXPECT_EQ(fl.back(), 9u);
}

TEST(Style, OnePointStrandsAndOddParametersDoNotBreak) {
  StrandSet in = cylinderSet(50, 2, 0.5, 1.0);
  StyleParams p = straysOnly(30, 0.6, 0.3, -5);
  p.clump.count = 4;
  p.frizz.amplitude = 0.5;
  p.frizz.frequency = std::numeric_limits<double>::quiet_NaN();
  p.clump.strength = std::numeric_limits<double>::infinity();
  const StrandSet out = style(in, p);
  for (float v : out.positions) ASSERT_TRUE(std::isfinite(v));
  for (float v : out.t) ASSERT_TRUE(v >= 0 && v <= 1);
  // A single point per strand: t = 0, nothing to resample.
  StrandSet one = cylinderSet(10, 2, 0.5, 1.0);
  one.pointsPerStrand = 1;
  one.positions.resize(30);
  one.t.assign(10, 0.0f);
  one.width.assign(10, float(kRootWidth));
  one.axis.resize(3);
  one.axisRadius.resize(1);
  const StrandSet o1 = style(one, p);
  for (float v : o1.positions) ASSERT_TRUE(std::isfinite(v));
  for (float v : o1.t) EXPECT_EQ(v, 0.0f);
}

// --- frizz ---------------------------------------------------------------------------------------------------

TEST(StyleFrizz, ZeroAmplitudeLeavesEverythingElseAsIs) {
  const StrandSet in = cylinderSet(400, 17, 0.5, 2.0);
  EXPECT_TRUE(sameOutput(style(in, frizzOnly(0.0)), in));
  // Beside other effects, amplitude 0 adds exactly nothing whatever its frequency.
  StyleParams a = straysOnly(20), b = straysOnly(20);
  a.clump.count = b.clump.count = 6;
  b.frizz.frequency = 13;
  EXPECT_TRUE(sameOutput(style(in, a), style(in, b)));
  // Nor do strays add anything to strands that are not strays: frizz alone equals frizz + strays there.
  StyleParams f = frizzOnly(0.4), fs = straysOnly(20);
  fs.frizz = f.frizz;
  const StrandSet x = style(in, f), y = style(in, fs);
  const int P = in.pointsPerStrand;
  for (int s = 0; s < in.strands; ++s)
    if (!(y.flags[size_t(s)] & kStrandStray)) {
      ASSERT_EQ(0, std::memcmp(&x.positions[size_t(s) * P * 3], &y.positions[size_t(s) * P * 3], P * 3 * sizeof(float)));
    }
}

TEST(StyleFrizz, IsPeriodicAlongThePointOrder) {
  // P − 1 = 60 intervals, 6 periods: the offset repeats every 10 points (straight axis, constant profile, R).
  const int P = 61;
  const StrandSet in = cylinderSet(200, P, 0.5, 3.0);
  StyleParams p = frizzOnly(0.5, 6);
  p.frizz.profile = kOne;
  const StrandSet out = style(in, p);
  double varies = 0;
  for (int s = 0; s < in.strands; ++s)
    for (int i = 0; i + 10 < P; ++i) {
      const Vec3 a = pt(out, s, i) - pt(in, s, i), b = pt(out, s, i + 10) - pt(in, s, i + 10);
      ASSERT_LE((a - b).norm(), 4e-7) << s << " " << i;  // float positions: a few ulps at unit scale
      varies = std::max(varies, (a - (pt(out, s, i + 5) - pt(in, s, i + 5))).norm());
    }
  EXPECT_GT(varies, 0.05);  // but it is not constant along the strand
}

TEST(StyleFrizz, OffsetIsPerpendicularToTheAxisAndBounded) {
  const StrandSet in = builtBentSet(500, 2);
  const double amplitude = 0.5;
  StyleParams p = frizzOnly(amplitude, 4);
  const StrandSet out = style(in, p);
  const int P = in.pointsPerStrand;
  double largest = 0;
  for (int s = 0; s < in.strands; ++s)
    for (int i = 0; i < P; ++i) {
      const Vec3 d = pt(out, s, i) - pt(in, s, i);
      const double bound = amplitude * in.axisRadius[size_t(i)] * p.frizz.profile.eval(in.t[size_t(s) * P + i]);
      ASSERT_LE(d.norm(), bound + 1e-6) << s << " " << i;
      ASSERT_LE(std::fabs(d.dot(axisTangent(in, i))), 2e-6) << s << " " << i;
      largest = std::max(largest, d.norm() / std::max(bound, 1e-9));
    }
  EXPECT_GT(largest, 0.6);  // the bound is approached, not merely respected
}

TEST(StyleFrizz, RootIsUntouchedWhenTheProfileStartsAtZero) {
  const StrandSet in = builtBentSet(300, 1);
  StyleParams p = frizzOnly(0.8, 5);
  ASSERT_EQ(p.frizz.profile.eval(0.0), 0.0);  // the default profile
  const StrandSet out = style(in, p);
  const int P = in.pointsPerStrand;
  bool moved = false;
  for (int s = 0; s < in.strands; ++s) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(out.positions[size_t(s) * P * 3 + c], in.positions[size_t(s) * P * 3 + c]);
    moved = moved || (pt(out, s, P - 1) - pt(in, s, P - 1)).norm() > 1e-3;
  }
  EXPECT_TRUE(moved);
  EXPECT_TRUE(sameBytes(out.t, in.t));
  EXPECT_TRUE(sameBytes(out.width, in.width));
}

TEST(StyleFrizz, StrandsWithoutAnAxisUseTheirMean) {
  // A hand-made set without axis data: the axis is the strands' mean, and frizz still works, ⟂ to it.
  StrandSet in = cylinderSet(300, 17, 0.5, 2.0);
  in.axis.clear();
  in.axisRadius.clear();
  const StrandSet out = style(in, frizzOnly(0.3));
  for (int s = 0; s < in.strands; ++s)
    for (int i = 0; i < in.pointsPerStrand; ++i) ASSERT_NEAR((pt(out, s, i) - pt(in, s, i)).z(), 0.0, 1e-6);
  EXPECT_FALSE(sameBytes(out.positions, in.positions));
}

// --- strays ----------------------------------------------------------------------------------------------------

TEST(StyleStrays, ChooseExactlyTheRoundedPercentage) {
  for (int S : {1, 7, 100, 999, 4000}) {
    const StrandSet in = cylinderSet(S, 3, 0.5, 1.0, 9);
    for (double pct : {0.0, 0.1, 1.5, 10.0, 50.0, 100.0}) {
      StrayParams sp;
      sp.percent = pct;
      const std::vector<int> c = chooseStrays(in, sp, 4, 1);
      ASSERT_EQ(c.size(), size_t(std::llround(pct / 100 * S))) << S << " " << pct;
      for (size_t k = 0; k < c.size(); ++k) {
        ASSERT_TRUE(c[k] >= 0 && c[k] < S);
        if (k > 0) {
          ASSERT_LT(c[k - 1], c[k]);  // ascending, no repeats
        }
      }
      // The styled set flags exactly these.
      const StrandSet out = style(in, straysOnly(pct), 4, 1);
      std::vector<int> flagged;
      for (int s = 0; s < S; ++s)
        if (out.flags[size_t(s)] & kStrandStray) flagged.push_back(s);
      ASSERT_EQ(flagged, c);
    }
  }
}

TEST(StyleStrays, SelectionFollowsTheDistributionRamp) {
  // r uniform in [0,1], weight w(r) = r, 5 % chosen: with so small a fraction, sampling without replacement is
  // close to P(r) ∝ r, so the fraction chosen with r > 0.5 is ∫½¹ r dr / ∫₀¹ r dr = 3/4 and the mean chosen r is
  // ∫ r² / ∫ r = 2/3. With m = 1000 their standard errors are 0.014 and 0.0075; tolerances are ~3.5 σ.
  const StrandSet in = cylinderSet(20000, 2, 0.5, 1.0, 21, /*uniformR=*/true);
  StrayParams sp;
  sp.percent = 5;
  sp.distribution = Ramp{{{0.0, 0.0}, {1.0, 1.0}}, Ramp::Interp::Linear};
  const std::vector<int> c = chooseStrays(in, sp, 8, 0);
  ASSERT_EQ(c.size(), 1000u);
  int outside = 0;
  double meanR = 0;
  for (int s : c) {
    outside += in.r[size_t(s)] > 0.5 ? 1 : 0;
    meanR += in.r[size_t(s)];
  }
  meanR /= double(c.size());
  EXPECT_NEAR(outside / double(c.size()), 0.75, 0.05);
  EXPECT_NEAR(meanR, 2.0 / 3.0, 0.025);
  // A flat ramp chooses uniformly: mean r = 1/2 (standard error 0.009).
  sp.distribution = kOne;
  double flatMean = 0;
  for (int s : chooseStrays(in, sp, 8, 0)) flatMean += in.r[size_t(s)];
  EXPECT_NEAR(flatMean / 1000.0, 0.5, 0.03);
}

TEST(StyleStrays, ZeroWeightStrandsOnlyWhenTheWeightedRunOut) {
  const StrandSet in = cylinderSet(2000, 2, 0.5, 1.0, 22, /*uniformR=*/true);
  StrayParams sp;
  sp.distribution = Ramp{{{0.0, 0.0}, {0.5, 0.0}, {0.6, 1.0}, {1.0, 1.0}}, Ramp::Interp::Linear};
  int weighted = 0;
  for (int s = 0; s < in.strands; ++s) weighted += sp.distribution.eval(in.r[size_t(s)]) > 0 ? 1 : 0;
  ASSERT_GT(weighted, 900);
  ASSERT_LT(weighted, 1300);
  sp.percent = 40;  // 800 < weighted
  for (int s : chooseStrays(in, sp, 3, 0)) ASSERT_GT(sp.distribution.eval(in.r[size_t(s)]), 0.0) << s;
  sp.percent = 80;  // 1600 > weighted: all of them, then zero-weight ones
  const std::vector<int> c = chooseStrays(in, sp, 3, 0);
  ASSERT_EQ(c.size(), 1600u);
  int chosenWeighted = 0;
  for (int s : c) chosenWeighted += sp.distribution.eval(in.r[size_t(s)]) > 0 ? 1 : 0;
  EXPECT_EQ(chosenWeighted, weighted);
}

TEST(StyleStrays, ChoiceIgnoresTheOtherEffects) {
  const StrandSet in = builtBentSet(800);
  StyleParams base = straysOnly(12);
  auto strayBits = [&](const StyleParams& p) {
    const StrandSet o = style(in, p);
    std::vector<uint32_t> bits(o.flags.size());
    for (size_t s = 0; s < bits.size(); ++s) bits[s] = o.flags[s] & kStrandStray;
    return bits;
  };
  const std::vector<uint32_t> ref = strayBits(base);
  StyleParams p = base;
  p.frizz.amplitude = 0.7;
  EXPECT_EQ(strayBits(p), ref);
  p.frizz.frequency = 2.5;
  EXPECT_EQ(strayBits(p), ref);
  p.clump.count = 5;
  EXPECT_EQ(strayBits(p), ref);
  p.clump.strength = 0.9;
  p.strays.amount = 1.4;
  p.strays.noise = 0.8;
  p.strays.length = -0.4;
  EXPECT_EQ(strayBits(p), ref);
  // ...and its seed does change it.
  EXPECT_NE(strayBits(base), [&] {
    const StrandSet o = style(in, base, 99);
    std::vector<uint32_t> bits(o.flags.size());
    for (size_t s = 0; s < bits.size(); ++s) bits[s] = o.flags[s] & kStrandStray;
    return bits;
  }());
}

TEST(StyleStrays, FlagsExactlyTheChosenAndKeepsTheOthers) {
  const StrandSet in = cylinderSet(1000, 9, 0.5, 2.0);
  const StyleParams p = straysOnly(15);
  const std::vector<int> c = chooseStrays(in, p.strays, 11, 2);
  const std::set<int> chosen(c.begin(), c.end());
  const StrandSet out = style(in, p);
  for (int s = 0; s < in.strands; ++s)
    EXPECT_EQ(out.flags[size_t(s)], in.flags[size_t(s)] | (chosen.count(s) ? kStrandStray : 0u)) << s;
  // Strands that are not strays keep their bytes; strays do not.
  const int P = in.pointsPerStrand;
  for (int s = 0; s < in.strands; ++s) {
    const bool same = std::memcmp(&in.positions[size_t(s) * P * 3], &out.positions[size_t(s) * P * 3],
                                  P * 3 * sizeof(float)) == 0;
    EXPECT_EQ(same, !chosen.count(s)) << s;
  }
}

TEST(StyleStrays, PushGrowsFromZeroAtTheRootAwayFromTheAxis) {
  const double R = 0.5, amount = 0.6;
  const StrandSet in = cylinderSet(1000, 17, R, 2.0);
  const int P = in.pointsPerStrand;
  for (double noise : {0.0, 0.4}) {
    const StrandSet out = style(in, straysOnly(20, amount, noise));
    for (int s = 0; s < in.strands; ++s) {
      if (!(out.flags[size_t(s)] & kStrandStray)) continue;
      ASSERT_EQ(pt(out, s, 0), pt(in, s, 0));  // t = 0: no push
      double prev = 0, factor = -1;
      for (int i = 1; i < P; ++i) {
        const Vec3 d = pt(out, s, i) - pt(in, s, i);
        const double t = in.t[size_t(s) * P + i], scale = amount * R * t * t;
        if (noise == 0) {
          // Pure radial push amount·factor·R·t², factor ∈ [0.5, 1.5) fixed per strand: grows with t.
          EXPECT_GT(d.norm(), prev);
          prev = d.norm();
          const double f = d.norm() / scale;
          if (factor < 0) factor = f;
          ASSERT_NEAR(f, factor, 1e-4 * factor + 1e-5 / scale);
          ASSERT_GE(f, 0.5 - 1e-4);
          ASSERT_LT(f, 1.5 + 1e-4);
          const Vec3 radial = Vec3(pt(in, s, i).x(), pt(in, s, i).y(), 0).normalized();
          ASSERT_NEAR(d.normalized().dot(radial), 1.0, 1e-5);
        } else {
          // With noise ν the push stays within 1.5·scale·|(1 + ν, ν)| and never along the axis.
          ASSERT_LE(d.norm(), 1.5 * scale * std::hypot(1 + noise, noise) + 1e-6);
          ASSERT_NEAR(d.z(), 0.0, 1e-6);
        }
      }
    }
  }
}

TEST(StyleStrays, AtTheAxisThePushFollowsTheStrandsAngle) {
  // Strands exactly on the axis have no "away": they take the frame normal rotated by θ, so they still spread.
  StrandSet in = cylinderSet(200, 9, 0.5, 2.0);
  for (int s = 0; s < in.strands; ++s)
    for (int i = 0; i < 9; ++i) in.positions[(size_t(s) * 9 + i) * 3] = in.positions[(size_t(s) * 9 + i) * 3 + 1] = 0;
  const StrandSet out = style(in, straysOnly(50, 0.6, 0.0));
  std::set<std::pair<int, int>> directions;
  for (int s = 0; s < in.strands; ++s) {
    if (!(out.flags[size_t(s)] & kStrandStray)) continue;
    const Vec3 d = pt(out, s, 8) - pt(in, s, 8);
    ASSERT_GT(d.norm(), 0.1);
    ASSERT_NEAR(d.z(), 0.0, 1e-6);
    directions.insert({int(std::floor(4 * d.x() / d.norm())), int(std::floor(4 * d.y() / d.norm()))});
  }
  EXPECT_GT(directions.size(), 4u);
}

TEST(StyleStrays, LengthChangeOnStraightStrandsIsExact) {
  // No push (amount 0): a stray of length L becomes the straight strand of length λ·L, λ = max(0.05, 1 + length·u),
  // evenly resampled, so t stays i/(P−1), the last t is 1 and width = rootWidth·taper(t).
  const int P = 17;
  const double L = 2.0;
  const StrandSet in = cylinderSet(1000, P, 0.5, L);
  for (double length : {0.5, -0.5, -3.0}) {
    const StrandSet out = style(in, straysOnly(20, 0.0, 0.0, length));
    double lo = 1e9, hi = -1e9;
    for (int s = 0; s < in.strands; ++s) {
      if (!(out.flags[size_t(s)] & kStrandStray)) {
        ASSERT_EQ(0, std::memcmp(&out.t[size_t(s) * P], &in.t[size_t(s) * P], P * sizeof(float)));
        continue;
      }
      const double lambda = pt(out, s, P - 1).z() / L;
      lo = std::min(lo, lambda);
      hi = std::max(hi, lambda);
      ASSERT_NEAR(arcLength(out, s), lambda * L, 1e-5);
      for (int i = 0; i < P; ++i) {
        ASSERT_NEAR(pt(out, s, i).z(), lambda * pt(in, s, i).z(), 1e-5);
        ASSERT_NEAR(pt(out, s, i).x(), pt(in, s, i).x(), 1e-6);
        const float t = out.t[size_t(s) * P + i];
        ASSERT_NEAR(t, double(i) / (P - 1), 1e-6);
        ASSERT_NEAR(out.width[size_t(s) * P + i], kRootWidth * kTaper.eval(t), 1e-8);
      }
      ASSERT_EQ(out.t[size_t(s) * P + P - 1], 1.0f);
    }
    // λ spans its range: [1, 1.5) for +0.5, (0.5, 1] for −0.5, clamped at 0.05 for −3.
    if (length == 0.5) {
      EXPECT_GE(lo, 1.0 - 1e-6);
      EXPECT_LT(hi, 1.5);
      EXPECT_GT(hi - lo, 0.4);
    } else if (length == -0.5) {
      EXPECT_GT(lo, 0.5);
      EXPECT_LE(hi, 1.0 + 1e-6);
    } else {
      EXPECT_NEAR(lo, 0.05, 1e-6);
    }
  }
}

TEST(StyleStrays, LengthChangeOnPushedStrandsScalesTheirArcLength) {
  // Pushed and wobbling strays: the same strand with and without length change (the same draws) has arc lengths
  // A₁ ≈ λ·A₀. Shorter strays are resampled on the pushed curve, so A₁ ≤ λ·A₀ (chords cut the corners, by less
  // than 1 % here); longer ones extend along the last segment, so A₁ = λ·A₀.
  const StrandSet in = builtBentSet(600, 3);
  const int P = in.pointsPerStrand;
  const StrandSet base = style(in, straysOnly(20, 0.8, 0.5, 0.0));
  for (double length : {0.6, -0.6}) {
    const StrandSet out = style(in, straysOnly(20, 0.8, 0.5, length));
    int checked = 0;
    for (int s = 0; s < in.strands; ++s) {
      if (!(out.flags[size_t(s)] & kStrandStray)) continue;
      const double a0 = arcLength(base, s), a1 = arcLength(out, s);
      ASSERT_EQ(pt(out, s, 0), pt(base, s, 0));
      const double ratio = a1 / a0;
      if (length > 0) {
        ASSERT_GE(ratio, 1.0 - 1e-5);
        ASSERT_LT(ratio, 1.6 + 1e-5);
        // Beyond the tip the strand goes straight on: the last point is λ·A₀ − A₀ past the old tip.
        const Vec3 dir = (pt(base, s, P - 1) - pt(base, s, P - 2)).normalized();
        const Vec3 beyond = pt(out, s, P - 1) - pt(base, s, P - 1);
        if (beyond.norm() > 1e-3) {
          ASSERT_NEAR(beyond.normalized().dot(dir), 1.0, 1e-4);
        }
      } else {
        ASSERT_GT(ratio, 0.4 - 1e-5);
        ASSERT_LE(ratio, 1.0 + 1e-5);
      }
      ASSERT_EQ(out.t[size_t(s) * P + P - 1], 1.0f);
      for (int i = 1; i < P; ++i) {
        ASSERT_GE(out.t[size_t(s) * P + i], out.t[size_t(s) * P + i - 1]);
        ASSERT_NEAR(out.width[size_t(s) * P + i], kRootWidth * kTaper.eval(out.t[size_t(s) * P + i]), 1e-8);
      }
      ++checked;
    }
    EXPECT_EQ(checked, 120);
  }
}

TEST(StyleStrays, ShorterStraysStayOnThePushedCurve) {
  // λ < 1: every resampled point lies on the strand as pushed (within float rounding), at λ·(its arc length).
  const StrandSet in = builtBentSet(400, 2);
  const int P = in.pointsPerStrand;
  const StrandSet base = style(in, straysOnly(25, 0.8, 0.5, 0.0));
  const StrandSet out = style(in, straysOnly(25, 0.8, 0.5, -0.7));
  for (int s = 0; s < in.strands; ++s) {
    if (!(out.flags[size_t(s)] & kStrandStray)) continue;
    for (int i = 0; i < P; ++i) {
      double best = 1e9;
      for (int j = 0; j + 1 < P; ++j) {
        const Vec3 a = pt(base, s, j), b = pt(base, s, j + 1), x = pt(out, s, i);
        const double f = std::clamp((x - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-30), 0.0, 1.0);
        best = std::min(best, (a + f * (b - a) - x).norm());
      }
      ASSERT_LE(best, 2e-6) << s << " " << i;
    }
  }
}

// --- clumping ---------------------------------------------------------------------------------------------------

TEST(StyleClump, StrandsJoinTheNearestCentreAndIdsFollowTheFormula) {
  const StrandSet in = cylinderSet(3000, 5, 0.5, 1.0);
  for (int C : {1, 7, 40, 333}) {
    StyleParams p;
    p.clump.count = C;
    const StrandSet out = style(in, p, 5, 3);
    const auto centres = clumpCentres(C, 5, 3);
    ASSERT_EQ(centres.size(), size_t(C));
    for (const auto& c : centres) ASSERT_LE(std::hypot(c.first, c.second), 1.0);
    for (int s = 0; s < in.strands; ++s) {
      // Brute force, with the stage's own (deterministic) angle.
      double sn, cs;
      det::sincos(in.theta[size_t(s)], sn, cs);
      const double x = in.r[size_t(s)] * cs, y = in.r[size_t(s)] * sn;
      int best = 0;
      double bestD = 1e300;
      for (int j = 0; j < C; ++j) {
        const double d = std::pow(centres[size_t(j)].first - x, 2) + std::pow(centres[size_t(j)].second - y, 2);
        if (d < bestD) bestD = d, best = j;
      }
      ASSERT_EQ(out.clump[size_t(s)], uint32_t(best)) << C << " " << s;  // in.clump = 0
    }
  }
}

TEST(StyleClump, FullStrengthPutsEveryMemberOnItsCentre) {
  for (bool built : {false, true}) {
    const StrandSet in = built ? builtBentSet(1200, 2) : cylinderSet(1200, 9, 0.5, 2.0);
    const int P = in.pointsPerStrand;
    StyleParams p;
    p.clump.count = 10;
    p.clump.strength = 1;
    p.clump.profile = kOne;
    const StrandSet out = style(in, p);
    // Centre curve = mean of the members' input points.
    std::map<uint32_t, std::vector<Vec3>> sum;
    std::map<uint32_t, int> members;
    for (int s = 0; s < in.strands; ++s) {
      std::vector<Vec3>& c = sum[out.clump[size_t(s)]];
      c.resize(size_t(P), Vec3::Zero());
      for (int i = 0; i < P; ++i) c[size_t(i)] += pt(in, s, i);
      ++members[out.clump[size_t(s)]];
    }
    EXPECT_GE(sum.size(), 9u);
    for (int s = 0; s < in.strands; ++s)
      for (int i = 0; i < P; ++i) {
        const Vec3 c = sum[out.clump[size_t(s)]][size_t(i)] / members[out.clump[size_t(s)]];
        ASSERT_LE((pt(out, s, i) - c).norm(), 1e-6) << s << " " << i;
      }
    EXPECT_TRUE(sameBytes(out.t, in.t));
  }
}

TEST(StyleClump, PullFollowsStrengthAndProfile) {
  const StrandSet in = cylinderSet(800, 9, 0.5, 2.0);
  const int P = in.pointsPerStrand;
  StyleParams p;
  p.clump.count = 6;
  p.clump.strength = 0;  // ids only
  const StrandSet ids = style(in, p);
  EXPECT_TRUE(sameBytes(ids.positions, in.positions));
  EXPECT_FALSE(sameBytes(ids.clump, in.clump));
  // Half strength, default profile (0 at the root, 1 at the tip): the root stays, the tip goes half way.
  p.clump.strength = 0.5;
  p.clump.profile = Ramp{{{0.0, 0.0}, {1.0, 1.0}}, Ramp::Interp::Linear};
  const StrandSet half = style(in, p);
  p.clump.strength = 1;
  p.clump.profile = kOne;
  const StrandSet full = style(in, p);
  EXPECT_TRUE(sameBytes(half.clump, ids.clump));
  for (int s = 0; s < in.strands; ++s)
    for (int i = 0; i < P; ++i) {
      const double w = 0.5 * double(i) / (P - 1);
      const Vec3 expect = pt(in, s, i) + w * (pt(full, s, i) - pt(in, s, i));
      ASSERT_LE((pt(half, s, i) - expect).norm(), 1e-6);
      if (i == 0) {
        ASSERT_EQ(pt(half, s, 0), pt(in, s, 0));
      }
    }
}

TEST(StyleClump, NeverMixesFractureCells) {
  // Three cells by angle sector; ids = cell·C + nearest centre, and each clump's centre is its own cell's mean.
  StrandSet in = cylinderSet(1500, 5, 0.5, 1.0);
  for (int s = 0; s < in.strands; ++s) in.clump[size_t(s)] = uint32_t(in.theta[size_t(s)] / (2 * kPi / 3)) % 3 + 1;
  const int C = 8, P = in.pointsPerStrand;
  StyleParams p;
  p.clump.count = C;
  p.clump.strength = 1;
  p.clump.profile = kOne;
  const StrandSet out = style(in, p);
  const StrandSet flat = style([&] {
    StrandSet noCells = in;
    std::fill(noCells.clump.begin(), noCells.clump.end(), 0u);
    return noCells;
  }(), p);
  std::map<uint32_t, std::set<uint32_t>> cellsOfId;
  std::map<uint32_t, Vec3> rootSum;
  std::map<uint32_t, int> members;
  for (int s = 0; s < in.strands; ++s) {
    const uint32_t id = out.clump[size_t(s)];
    ASSERT_EQ(id, in.clump[size_t(s)] * C + flat.clump[size_t(s)]);  // the formula, same nearest centre
    cellsOfId[id].insert(in.clump[size_t(s)]);
    rootSum[id] = rootSum.count(id) ? Vec3(rootSum[id] + pt(in, s, 0)) : pt(in, s, 0);
    ++members[id];
  }
  for (const auto& kv : cellsOfId) EXPECT_EQ(kv.second.size(), 1u);
  for (int s = 0; s < in.strands; ++s) {
    const uint32_t id = out.clump[size_t(s)];
    ASSERT_LE((pt(out, s, 0) - rootSum[id] / members[id]).norm(), 1e-6);
  }
  (void)P;
  // Clumping off: ids are the cells.
  EXPECT_TRUE(sameBytes(style(in, frizzOnly(0.2)).clump, in.clump));
}

TEST(StyleClump, ManySparseCellsGroupLikeFewDenseOnes) {
  // Cell ids far apart (the sorted grouping path) give the same positions as compact ones.
  StrandSet dense = cylinderSet(600, 5, 0.5, 1.0), sparse = dense;
  for (int s = 0; s < dense.strands; ++s) {
    dense.clump[size_t(s)] = uint32_t(s % 4);
    sparse.clump[size_t(s)] = uint32_t(s % 4) * 100000u;
  }
  StyleParams p;
  p.clump.count = 30;
  p.clump.strength = 0.8;
  EXPECT_TRUE(sameBytes(style(dense, p).positions, style(sparse, p).positions));
}

// --- timing (printed, never asserted) --------------------------------------------------------------------------

TEST(StyleTiming, PrintsTheTimeForABenchmarkTube) {
  StrandSet big = cylinderSet(4000, 32, 0.5, 3.0);  // the benchmark tube's shape: 4000 × 32
  StrandSet out = big;
  const StrandOutput o{out.positions.data(), out.t.data(), out.width.data(), out.flags.data(), out.clump.data()};
  auto time = [&](const StyleParams& p) {
    const int runs = 20;
    styleStrandsInto(big, p, 1, 0, kRootWidth, kTaper, o);  // warm
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < runs; ++k) styleStrandsInto(big, p, uint64_t(k), 0, kRootWidth, kTaper, o);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / runs;
  };
  StyleParams all = straysOnly(10, 0.6, 0.3, 0.2);
  all.clump.count = 20;
  all.frizz.amplitude = 0.3;
  StyleParams clump;
  clump.clump.count = 20;
  std::printf("[ style 4000x32 ] copy %.3f ms, clump %.3f ms, frizz %.3f ms, strays %.3f ms, all %.3f ms\n",
              time(StyleParams{}), time(clump), time(frizzOnly(0.3)), time(straysOnly(10, 0.6, 0.3, 0.2)), time(all));
}

// --- the memo (StyleMemo): strays and clump groups reused across restyles, keyed by exactly their inputs ---------

namespace {

// Style `in` with a memo tagged `set`, into a copy of `in`.
StrandSet styleWithMemo(const StrandSet& in, const StyleParams& p, StyleMemo& memo, uint64_t set = 1,
                        uint64_t seed = 11, int tube = 2) {
  StrandSet out = in;
  StrandOutput o{out.positions.data(), out.t.data(), out.width.data(), out.flags.data(), out.clump.data()};
  o.keep = &memo;
  o.set = set;
  styleStrandsInto(in, p, seed, tube, kRootWidth, kTaper, o);
  return out;
}

StyleParams memoStyle() {
  StyleParams p;
  p.clump.count = 6;
  p.clump.strength = 0.5;
  p.frizz.amplitude = 0.2;
  p.strays.percent = 5;  // 20 of 400
  p.strays.length = 0.3;
  return p;
}

// A memo whose strays and clumps are wrong on purpose (valid lists, other strands, other groups): a pass that reads
// it gives another output than one that computes them, so the tests see which one happened.
void poison(StyleMemo& memo, bool strays, bool candidates, bool clumps) {
  if (strays)
    for (int& s : memo.strays.chosen) s = (s + 1) % 400;
  if (strays) std::sort(memo.strays.chosen.begin(), memo.strays.chosen.end());
  if (candidates) {
    for (StrayCandidate& c : memo.strays.candidates) c.key = -double(c.index);  // the lowest indices win
    memo.strays.partitioned = 0;  // new keys: no earlier pick holds
  }
  if (clumps) {
    for (uint32_t& i : memo.clumps.index) i = (i + 1) % uint32_t(memo.clumps.count);
    for (double& c : memo.clumps.centre) c += 0.01;
  }
}

}  // namespace

TEST(StyleMemo, AMatchingMemoIsReadAndItsResultsAreTheComputedOnes) {
  const StrandSet in = builtBentSet(400);
  StyleMemo memo;
  const StyleParams base = memoStyle();
  EXPECT_TRUE(sameOutput(styleWithMemo(in, base, memo), style(in, base))) << "filling the memo changes nothing";
  EXPECT_EQ(memo.set, 1u);
  EXPECT_EQ(memo.strays.chosen, chooseStrays(in, base.strays, 11, 2));
  EXPECT_EQ(memo.clumps.count, 6);
  EXPECT_EQ(memo.clumps.group.size(), 400u);
  // A restyle that reads neither key (frizz, clump strength and profile, stray shape) gives a fresh pass's bytes...
  StyleParams p = base;
  p.frizz.amplitude = 0.35;
  p.frizz.frequency = 3;
  p.clump.strength = 0.9;
  p.strays.amount = 1.1;
  p.strays.length = -0.2;
  EXPECT_TRUE(sameOutput(styleWithMemo(in, p, memo), style(in, p)));
  // ...because it reads the memo: poisoned, the output is the poison's.
  poison(memo, true, false, true);
  const StrandSet poisoned = styleWithMemo(in, p, memo);
  EXPECT_FALSE(sameBytes(poisoned.flags, style(in, p).flags)) << "the poisoned strays were read";
  EXPECT_FALSE(sameBytes(poisoned.clump, style(in, p).clump)) << "the poisoned clump ids were read";
  // A percent that rounds to the same count keeps the choice (5 % and 5.1 % of 400 are 20).
  p.strays.percent = 5.1;
  EXPECT_TRUE(sameBytes(styleWithMemo(in, p, memo).flags, poisoned.flags));
}

TEST(StyleMemo, EveryKeyOfAPartRecomputesItOnAChange) {
  const StrandSet in = builtBentSet(400);
  const StyleParams base = memoStyle();
  struct Case {
    const char* name;
    std::function<void(StyleParams&)> change;
    uint64_t set, seed;
    int tube;
    bool strays, candidates, clumps;  // which parts the change must recompute
  };
  const std::vector<Case> cases = {
      {"stray count", [](StyleParams& p) { p.strays.percent = 8; }, 1, 11, 2, true, false, false},
      {"stray distribution", [](StyleParams& p) { p.strays.distribution.keys = {{0, 1}, {1, 0.2}}; }, 1, 11, 2,
       true, true, false},
      {"distribution interpolation", [](StyleParams& p) { p.strays.distribution.interp = Ramp::Interp::Smooth; },
       1, 11, 2, true, true, false},
      {"clump count", [](StyleParams& p) { p.clump.count = 7; }, 1, 11, 2, false, false, true},
      {"seed", [](StyleParams&) {}, 1, 12, 2, true, true, true},
      {"tube stream", [](StyleParams&) {}, 1, 11, 3, true, true, true},
      {"another set", [](StyleParams&) {}, 2, 11, 2, true, true, true},
      {"an unnamed set", [](StyleParams&) {}, 0, 11, 2, true, true, true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    StyleParams p = base;
    c.change(p);
    const StrandSet want = styleStrands(in, p, c.seed, c.tube, kRootWidth, kTaper);
    // Poison only the part the change must recompute: the output is exact only if it was recomputed.
    StyleMemo memo;
    styleWithMemo(in, base, memo);
    poison(memo, c.strays, c.candidates, c.clumps);
    EXPECT_TRUE(sameOutput(styleWithMemo(in, p, memo, c.set, c.seed, c.tube), want));
    EXPECT_EQ(memo.strays.chosen, chooseStrays(in, p.strays, c.seed, c.tube)) << "the memo now holds the new choice";
    // The part the change does not read is still read from the memo (poisoned, the output differs).
    if (!c.strays || !c.clumps) {
      StyleMemo kept;
      styleWithMemo(in, base, kept);
      poison(kept, !c.strays, false, !c.clumps);
      EXPECT_FALSE(sameOutput(styleWithMemo(in, p, kept, c.set, c.seed, c.tube), want));
    }
  }
  // A new stray count picks again among the kept candidates (poisoned: the lowest indices win).
  StyleMemo memo;
  styleWithMemo(in, base, memo);
  poison(memo, false, true, false);
  StyleParams more = base;
  more.strays.percent = 2.5;
  styleWithMemo(in, more, memo);
  std::vector<int> lowest(10);
  for (int k = 0; k < 10; ++k) lowest[size_t(k)] = k;
  EXPECT_EQ(memo.strays.chosen, lowest);
}

// A stray percent drag picks again among the kept candidates, searching only the prefix an earlier pick left
// (fewer strays) or the rest (more): every pick is chooseStrays' own.
TEST(StyleMemo, StrayPercentChangesPickWhatChooseStraysPicks) {
  const StrandSet in = builtBentSet(400);
  StyleMemo memo;
  StyleParams p = memoStyle();
  for (double percent : {5.0, 2.0, 7.5, 7.5, 12.0, 0.3, 0.0, 3.0, 100.0, 40.0, 4.9, 5.1}) {
    SCOPED_TRACE(percent);
    p.strays.percent = percent;
    const StrandSet got = styleWithMemo(in, p, memo);
    EXPECT_EQ(memo.strays.chosen, chooseStrays(in, p.strays, 11, 2));
    EXPECT_TRUE(sameOutput(got, style(in, p)));
  }
}

TEST(StyleMemo, StyleOffAndBackKeepsTheClumpsAndAnInconsistentSetClearsIt) {
  const StrandSet in = builtBentSet(400);
  StyleMemo memo;
  styleWithMemo(in, memoStyle(), memo);
  EXPECT_TRUE(sameOutput(styleWithMemo(in, StyleParams{}, memo), in)) << "style off: a plain copy";
  EXPECT_TRUE(memo.clumps.valid) << "kept for the style's return";
  EXPECT_TRUE(memo.strays.candidates.empty() && memo.strayPush.push.empty()) << "strays off: not held";
  EXPECT_TRUE(sameOutput(styleWithMemo(in, memoStyle(), memo), style(in, memoStyle())));
  StrandSet broken = in;
  broken.r.pop_back();
  styleWithMemo(broken, memoStyle(), memo);
  EXPECT_EQ(memo.set, 0u);
  EXPECT_FALSE(memo.strays.chosenValid || memo.strays.candidatesValid || memo.clumps.valid);
}

// Strays off, with the style on or off, drops their candidates and pushes (StyleMemo::releaseStrays: 21 MB at 5 %
// of the benchmark groom); back on, they are made again and give a fresh pass's bytes, frizz restyles included.
TEST(StyleMemo, StraysOffReleaseTheirPartAndComeBackExact) {
  const StrandSet in = builtBentSet(400);
  StyleParams on = memoStyle();
  on.strays.amount = 0.8;  // a push to keep
  StyleMemo memo;
  styleWithMemo(in, on, memo);
  ASSERT_FALSE(memo.strays.candidates.empty());
  ASSERT_FALSE(memo.strayPush.push.empty()) << "the push is kept while strays are on";
  StyleParams off = on;
  off.strays.percent = 0;
  EXPECT_TRUE(sameOutput(styleWithMemo(in, off, memo), style(in, off)));
  EXPECT_TRUE(memo.strays.candidates.empty());
  EXPECT_EQ(memo.strays.candidates.capacity(), 0u) << "released, not only cleared";
  EXPECT_TRUE(memo.strayPush.push.empty() && memo.strayPush.strays.empty());
  EXPECT_EQ(memo.strayPush.push.capacity(), 0u);
  EXPECT_TRUE(memo.clumps.valid) << "the clump groups stay";
  EXPECT_TRUE(sameOutput(styleWithMemo(in, on, memo), style(in, on))) << "back on";
  StyleParams frizzed = on;
  frizzed.frizz.amplitude = 0.3;
  EXPECT_TRUE(sameOutput(styleWithMemo(in, frizzed, memo), style(in, frizzed))) << "a frizz restyle after";
  // A count that rounds to none is off too (0.1 % of 400 strands).
  StyleParams few = on;
  few.strays.percent = 0.1;
  EXPECT_TRUE(sameOutput(styleWithMemo(in, few, memo), style(in, few)));
  EXPECT_TRUE(memo.strays.candidates.empty() && memo.strayPush.push.empty());
}

// The strays' push is kept for a frizz restyle (StyleMemo::StrayPush): each stray's read while its shape draws,
// amount, noise and the pull are the same, computed again when any of them changes.
TEST(StyleMemo, TheStraysPushIsReadForAFrizzRestyleAndRecomputedWhenItsInputsChange) {
  const StrandSet in = builtBentSet(400);
  const StyleParams base = memoStyle();  // 20 strays of 400: kept (at most one strand in 20)
  auto poisoned = [&](const StyleParams& first) {
    StyleMemo memo;
    styleWithMemo(in, first, memo);
    EXPECT_TRUE(memo.strayPush.valid);
    EXPECT_EQ(memo.strayPush.strays.size(), 20u);
    for (double& v : memo.strayPush.push) v += 0.01;
    return memo;
  };
  struct Case {
    const char* name;
    std::function<void(StyleParams&)> change;
    uint64_t seed;
    int tube;
    bool recomputed;
  };
  const std::vector<Case> cases = {
      {"frizz amplitude", [](StyleParams& p) { p.frizz.amplitude = 0.4; }, 11, 2, false},
      {"frizz frequency and profile", [](StyleParams& p) { p.frizz.frequency = 2; p.frizz.profile.keys = {{0, 1}, {1, 1}}; },
       11, 2, false},
      {"stray length", [](StyleParams& p) { p.strays.length = -0.3; }, 11, 2, false},
      {"stray amount", [](StyleParams& p) { p.strays.amount = 0.9; }, 11, 2, true},
      {"stray noise", [](StyleParams& p) { p.strays.noise = 0.6; }, 11, 2, true},
      {"clump strength", [](StyleParams& p) { p.clump.strength = 0.8; }, 11, 2, true},
      {"clump profile", [](StyleParams& p) { p.clump.profile.keys = {{0, 0.2}, {1, 1}}; }, 11, 2, true},
      {"clump count", [](StyleParams& p) { p.clump.count = 5; }, 11, 2, true},
      {"no pull", [](StyleParams& p) { p.clump.strength = 0; }, 11, 2, true},
      {"seed", [](StyleParams&) {}, 12, 2, true},
      {"tube", [](StyleParams&) {}, 11, 4, true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    StyleParams p = base;
    c.change(p);
    StyleMemo memo = poisoned(base);
    const StrandSet got = styleWithMemo(in, p, memo, 1, c.seed, c.tube);
    const StrandSet want = styleStrands(in, p, c.seed, c.tube, kRootWidth, kTaper);
    EXPECT_EQ(sameOutput(got, want), c.recomputed) << "recomputed (exact) or read (the poison shows)";
    EXPECT_TRUE(sameBytes(got.flags, want.flags));
    if (c.recomputed) {  // and kept anew: a frizz restyle after it reads the new push, exactly
      StyleParams q = p;
      q.frizz.amplitude = 0.05;
      EXPECT_TRUE(sameOutput(styleWithMemo(in, q, memo, 1, c.seed, c.tube),
                             styleStrands(in, q, c.seed, c.tube, kRootWidth, kTaper)));
    }
  }
  // Other strays (a distribution or percent change): a strand that stays a stray keeps its push (it reads nothing
  // of the others), a new one computes its own.
  {
    StyleParams p = base;
    p.strays.distribution.keys = {{0, 1}, {1, 0.5}};
    const std::vector<int> before = chooseStrays(in, base.strays, 11, 2), after = chooseStrays(in, p.strays, 11, 2);
    StyleMemo memo = poisoned(base);
    const StrandSet got = styleWithMemo(in, p, memo), want = style(in, p);
    const size_t P = size_t(in.pointsPerStrand);
    size_t carried = 0, fresh = 0;
    for (int s : after) {
      const bool was = std::binary_search(before.begin(), before.end(), s);
      const bool exact = std::memcmp(&got.positions[size_t(s) * P * 3], &want.positions[size_t(s) * P * 3],
                                     P * 3 * sizeof(float)) == 0;
      EXPECT_EQ(exact, !was) << "stray " << s;
      (was ? carried : fresh) += 1;
    }
    EXPECT_GT(carried, 0u);
    EXPECT_GT(fresh, 0u);
    EXPECT_EQ(memo.strayPush.strays, after) << "kept for the new strays";
  }
  // A push of nothing adds nothing (not even +0, which would turn −0 into +0): amount 0, poisoned, still exact.
  StyleParams still = base;
  still.strays.amount = 0;
  StyleMemo memo;
  styleWithMemo(in, still, memo);
  EXPECT_TRUE(memo.strayPush.valid);
  for (double& v : memo.strayPush.push) v += 0.01;
  still.frizz.amplitude = 0.3;
  EXPECT_TRUE(sameOutput(styleWithMemo(in, still, memo), style(in, still)));
  // More strays than one strand in 20: not kept.
  StyleParams many = base;
  many.strays.percent = 10;
  StyleMemo big;
  styleWithMemo(in, many, big);
  EXPECT_FALSE(big.strayPush.valid);
  EXPECT_TRUE(sameOutput(styleWithMemo(in, many, big), style(in, many)));
}

// The frame and the explicit-strand list are kept per set too; deferred (explicitOnly) passes with the memo write
// exactly what passes without it do.
TEST(StyleMemo, DeferredPassesWithAndWithoutTheMemoWriteTheSame) {
  const StrandSet in = builtBentSet(400);
  StyleMemo memo;
  for (const StyleParams& p : {memoStyle(), frizzOnly(0.3), straysOnly(4), StyleParams{}, memoStyle()}) {
    StrandSet a = in, b = in;
    for (StrandSet* o : {&a, &b}) {
      std::fill(o->positions.begin(), o->positions.end(), 0.0f);
      std::fill(o->t.begin(), o->t.end(), 0.0f);
    }
    StrandOutput oa{a.positions.data(), a.t.data(), a.width.data(), a.flags.data(), a.clump.data()};
    StrandOutput ob = StrandOutput{b.positions.data(), b.t.data(), b.width.data(), b.flags.data(), b.clump.data()};
    oa.explicitOnly = ob.explicitOnly = true;
    oa.keep = &memo;
    oa.set = 1;
    styleStrandsInto(in, p, 11, 2, kRootWidth, kTaper, oa);
    styleStrandsInto(in, p, 11, 2, kRootWidth, kTaper, ob);
    EXPECT_TRUE(sameOutput(a, b));
    EXPECT_TRUE(memo.ownValid);
  }
  EXPECT_TRUE(memo.frameValid);
}
