// Ramps (linear, monotone cubic) and the radial inverse-CDF sampler (docs/method.md §7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hairtubes/ramp.h"
#include "hairtubes/rng.h"
#include "hairtubes/strands.h"

using namespace hairtubes;

namespace {
Ramp make(std::vector<std::pair<double, double>> keys, Ramp::Interp interp) {
  Ramp r;
  r.keys = std::move(keys);
  r.interp = interp;
  return r;
}
}  // namespace

TEST(Ramp, DefaultIsOne) {
  Ramp r;
  for (double x : {-1.0, 0.0, 0.3, 1.0, 2.0}) EXPECT_EQ(r.eval(x), 1.0);
}

TEST(Ramp, LinearAtKeysAndBetween) {
  const Ramp r = make({{0, 0}, {0.5, 1}, {1, 0.5}}, Ramp::Interp::Linear);
  EXPECT_EQ(r.eval(0), 0);
  EXPECT_EQ(r.eval(0.5), 1);
  EXPECT_EQ(r.eval(1), 0.5);
  EXPECT_DOUBLE_EQ(r.eval(0.25), 0.5);
  EXPECT_DOUBLE_EQ(r.eval(0.75), 0.75);
  EXPECT_DOUBLE_EQ(r.eval(0.1), 0.2);
}

TEST(Ramp, ClampsOutsideKeys) {
  for (auto interp : {Ramp::Interp::Linear, Ramp::Interp::Smooth}) {
    const Ramp r = make({{0.2, 0.3}, {0.8, 0.9}}, interp);
    EXPECT_EQ(r.eval(-5), 0.3);
    EXPECT_EQ(r.eval(0.1), 0.3);
    EXPECT_EQ(r.eval(0.9), 0.9);
    EXPECT_EQ(r.eval(7), 0.9);
    EXPECT_EQ(r.eval(std::nan("")), 0.3);  // NaN never escapes
  }
}

TEST(Ramp, SingleKeyIsConstantAndEmptyIsOne) {
  EXPECT_EQ(make({{0.4, 0.7}}, Ramp::Interp::Smooth).eval(0.9), 0.7);
  EXPECT_EQ(make({}, Ramp::Interp::Linear).eval(0.5), 1.0);
}

TEST(Ramp, UnsortedKeysAreSorted) {
  const Ramp a = make({{1, 0.5}, {0, 0}, {0.5, 1}}, Ramp::Interp::Smooth);
  const Ramp b = make({{0, 0}, {0.5, 1}, {1, 0.5}}, Ramp::Interp::Smooth);
  for (double x = -0.1; x <= 1.1; x += 0.01) EXPECT_EQ(a.eval(x), b.eval(x));
}

TEST(Ramp, SmoothAtKeysAndKnownValues) {
  // Collinear keys: every tangent is the common slope, the Hermite cubic is the line.
  const Ramp line = make({{0, 0}, {0.5, 0.5}, {1, 1}}, Ramp::Interp::Smooth);
  for (double x = 0; x <= 1; x += 0.05) EXPECT_NEAR(line.eval(x), x, 1e-15);
  // (0,0),(0.5,1),(1,1): m0 = δ0 = 2, m1 = 0 (flat neighbour), m2 = 0.
  // At s = ½ of segment 0 (h = ½): h00·0 + h10·h·2 + h01·1 + h11·h·0 = 0.125·0.5·2 + 0.5 = 0.625.
  const Ramp r = make({{0, 0}, {0.5, 1}, {1, 1}}, Ramp::Interp::Smooth);
  EXPECT_EQ(r.eval(0), 0);
  EXPECT_EQ(r.eval(0.5), 1);
  EXPECT_EQ(r.eval(1), 1);
  EXPECT_DOUBLE_EQ(r.eval(0.25), 0.625);
  for (double x = 0.5; x <= 1; x += 0.01) EXPECT_DOUBLE_EQ(r.eval(x), 1.0);  // flat stays flat
}

TEST(Ramp, SmoothIsMonotoneWithoutOvershoot) {
  // A near-step: a plain cubic spline overshoots both plateaus here.
  const std::vector<std::pair<double, double>> keys{{0, 0}, {0.3, 0.02}, {0.4, 1}, {0.7, 1.05}, {1, 3}};
  const Ramp r = make(keys, Ramp::Interp::Smooth);
  double prev = r.eval(0);
  for (int i = 1; i <= 10000; ++i) {
    const double x = i / 10000.0;
    const double y = r.eval(x);
    EXPECT_GE(y, prev - 1e-15) << x;
    prev = y;
    // Within each interval the curve stays between its end values.
    for (size_t k = 0; k + 1 < keys.size(); ++k)
      if (x >= keys[k].first && x <= keys[k + 1].first) {
        EXPECT_GE(y, keys[k].second - 1e-15);
        EXPECT_LE(y, keys[k + 1].second + 1e-15);
      }
  }
  // A bump: the maximum is the key, not above it.
  const Ramp bump = make({{0, 0}, {0.5, 1}, {1, 0}}, Ramp::Interp::Smooth);
  for (double x = 0; x <= 1; x += 0.001) EXPECT_LE(bump.eval(x), 1.0);
}

TEST(RadialSampler, UniformIsSqrt) {
  const RadialSampler s(Ramp{});
  for (int i = 0; i <= 100000; ++i) {
    const double u = i / 100000.0;
    ASSERT_NEAR(s.radius(u), std::sqrt(u), 1e-4) << u;
  }
  for (double r = 0; r <= 1; r += 0.001) EXPECT_NEAR(s.cdf(r), r * r, 1e-12);
  EXPECT_EQ(s.radius(0), 0);
  EXPECT_EQ(s.radius(1), 1);
  EXPECT_EQ(s.radius(-1), 0);
  EXPECT_EQ(s.radius(2), 1);
  EXPECT_EQ(s.radius(std::nan("")), 0);
}

TEST(RadialSampler, LinearDensityIsCubeRoot) {
  // ρ(r) = r: C(r) = ∫₀ʳ 2s² ds / (2/3) = r³, so r = u^{1/3}.
  const RadialSampler s(make({{0, 0}, {1, 1}}, Ramp::Interp::Linear));
  for (double r = 0; r <= 1; r += 0.001) EXPECT_NEAR(s.cdf(r), r * r * r, 1e-6);
  for (int i = 1; i <= 100000; ++i) {
    const double u = i / 100000.0;
    ASSERT_NEAR(s.radius(u), std::cbrt(u), 1e-4) << u;
  }
  // Inside the first table step (r < 1/1024) the interpolation is coarser; still within one step.
  for (double u = 1e-12; u < 1e-5; u *= 1.5) EXPECT_NEAR(s.radius(u), std::cbrt(u), 1.0 / 1024);
}

TEST(RadialSampler, ZeroRampFallsBackToUniform) {
  const RadialSampler s(make({{0, 0}, {1, 0}}, Ramp::Interp::Smooth));
  for (double u = 0; u <= 1; u += 0.01) {
    const double r = s.radius(u);
    ASSERT_TRUE(std::isfinite(r));
    EXPECT_NEAR(r, std::sqrt(u), 1e-4);
  }
}

TEST(RadialSampler, ZeroInnerDensityLeavesTheCoreEmpty) {
  // ρ = 0 for r < 0.5: no radius below 0.5 is ever drawn.
  const RadialSampler s(make({{0, 0}, {0.5, 0}, {0.5001, 1}, {1, 1}}, Ramp::Interp::Linear));
  for (double u = 1e-9; u <= 1; u += 0.001) EXPECT_GE(s.radius(u), 0.5 - 1e-3);
}

namespace {
// Kolmogorov–Smirnov distance between sampled radii and a target CDF.
template <class Cdf>
double ksDistance(std::vector<double> r, Cdf target) {
  std::sort(r.begin(), r.end());
  const double n = double(r.size());
  double d = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const double c = target(r[i]);
    d = std::max({d, std::fabs(c - i / n), std::fabs(c - (i + 1) / n)});
  }
  return d;
}
}  // namespace

TEST(RadialSampler, SampledRadiiMatchTargetCdf) {
  // 20k inner coordinates (the real sampler path: sunflower + jitter + ramp).
  const Ramp linear = make({{0, 0}, {1, 1}}, Ramp::Interp::Linear);
  std::vector<double> radii;
  for (auto& rt : innerCoordinates(20000, linear, 0.5, 7, 3)) radii.push_back(rt.first);
  EXPECT_LT(ksDistance(radii, [](double r) { return r * r * r; }), 0.01);

  // A smooth, bumpy ramp against an independent fine midpoint-rule integral of ρ(s)·2s.
  const Ramp bumpy = make({{0, 0.2}, {0.4, 1.0}, {0.8, 0.1}, {1, 0.6}}, Ramp::Interp::Smooth);
  const int M = 200000;
  std::vector<double> table(M + 1, 0.0);
  for (int i = 0; i < M; ++i) {
    const double s = (i + 0.5) / M;
    table[i + 1] = table[i] + bumpy.eval(s) * 2 * s / M;
  }
  auto target = [&](double r) {
    const double x = std::min(1.0, std::max(0.0, r)) * M;
    const int i = std::min(int(x), M - 1);
    return (table[i] + (x - i) * (table[i + 1] - table[i])) / table[M];
  };
  radii.clear();
  for (auto& rt : innerCoordinates(20000, bumpy, 1.0, 11, 0)) radii.push_back(rt.first);
  EXPECT_LT(ksDistance(radii, target), 0.01);
  // Pure random draws through radius() as well (statistical, fixed seed).
  const RadialSampler s(bumpy);
  radii.clear();
  Rng rng(12345);
  for (int i = 0; i < 20000; ++i) radii.push_back(s.radius(rng.uniform()));
  EXPECT_LT(ksDistance(radii, target), 0.01);
}

// The hinted search walks to the node std::lower_bound finds, from any hint: the same radius to the bit, over
// ramps with flat zero stretches (runs of equal C), steps and the ends, with u in order (the sunflower's) and not.
TEST(RadialSampler, HintedSearchEqualsTheBinarySearch) {
  const Ramp ramps[] = {
      Ramp{},
      make({{0, 0}, {0.5, 0}, {0.5001, 1}, {1, 1}}, Ramp::Interp::Linear),
      make({{0, 1}, {0.3, 0}, {0.6, 0}, {0.61, 2}, {1, 0}}, Ramp::Interp::Linear),
      make({{0, 0.2}, {0.4, 3}, {0.7, 0.1}, {1, 1}}, Ramp::Interp::Smooth),
      make({{0, 0}, {1, 0}}, Ramp::Interp::Smooth),
  };
  Rng rng(7);
  size_t compared = 0;
  for (const Ramp& ramp : ramps) {
    const RadialSampler s(ramp);
    size_t inOrder = 0;
    for (int i = 0; i <= 4000; ++i) {
      const double u = i / 4000.0;
      const double want = s.radius(u);
      size_t any = size_t(rng.next() % 2000);  // past the last node, too
      EXPECT_EQ(s.radius(u, inOrder), want) << "u " << u;
      EXPECT_EQ(s.radius(u, any), want) << "u " << u;
      const double v = rng.uniform();
      EXPECT_EQ(s.radius(v, inOrder), s.radius(v)) << "u " << v;
      compared += 3;
    }
    for (double u : {0.0, -1.0, 1.0, 2.0, std::nan("")}) {
      size_t hint = 512;
      EXPECT_EQ(s.radius(u, hint), s.radius(u));
    }
  }
  EXPECT_EQ(compared, 5u * 4001 * 3);
}

// The shared sampler is a fresh one's table, bit for bit, whatever ramp came before; an equal ramp reuses the
// table, and ramps that differ only in a zero's sign, a NaN key or the interpolation get their own.
TEST(RadialSampler, SharedSamplerIsAFreshOne) {
  const Ramp ramps[] = {
      Ramp{},
      make({{0, 0}, {0.5, 0}, {0.5001, 1}, {1, 1}}, Ramp::Interp::Linear),
      make({{0, 0}, {0.5, 0}, {0.5001, 1}, {1, 1}}, Ramp::Interp::Smooth),
      make({{0, 0.2}, {0.4, 3}, {0.7, 0.1}, {1, 1}}, Ramp::Interp::Smooth),
      make({{-0.0, 1}, {1, 1}}, Ramp::Interp::Linear),
      make({{0, std::nan("")}, {1, 1}}, Ramp::Interp::Linear),
      Ramp{},
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (const Ramp& ramp : ramps) {
      const RadialSampler fresh(ramp);
      const RadialSampler& shared = sharedRadialSampler(ramp);
      EXPECT_EQ(&sharedRadialSampler(ramp), &shared);  // the same ramp again: the same table
      for (int i = 0; i <= 1000; ++i) {
        const double u = i / 1000.0;
        ASSERT_EQ(shared.radius(u), fresh.radius(u)) << u;
        ASSERT_EQ(shared.cdf(u), fresh.cdf(u)) << u;
      }
    }
  }
  // innerCoordinates through it: the same coordinates for a ramp whatever was sampled in between.
  const Ramp bumpy = make({{0, 0.2}, {0.4, 3}, {0.7, 0.1}, {1, 1}}, Ramp::Interp::Smooth);
  const auto first = innerCoordinates(3000, bumpy, 0.5, 3, 2);
  (void)innerCoordinates(100, Ramp{}, 0.5, 3, 2);
  EXPECT_EQ(innerCoordinates(3000, bumpy, 0.5, 3, 2), first);
}

TEST(RampEvaluator, AgreesWithRampEvalBitForBit) {
  // Random ramps, linear and smooth, 0–12 keys, unsorted with duplicate x (steps); x inside, at the keys, outside
  // and NaN. eval and evalScaled must give exactly what Ramp::eval does (the strands' taper depends on it).
  Rng rng(77);
  for (int trial = 0; trial < 400; ++trial) {
    Ramp ramp;
    ramp.interp = trial % 2 ? Ramp::Interp::Smooth : Ramp::Interp::Linear;
    ramp.keys.clear();
    const int n = trial % 13;
    for (int k = 0; k < n; ++k) {
      const double x = trial % 5 == 0 ? std::floor(rng.uniform() * 4) / 4 : rng.uniform();
      ramp.keys.emplace_back(x, trial % 7 == 0 ? 0.5 : rng.uniform() * 2);
    }
    const RampEvaluator ev(ramp);
    std::vector<float> t;
    for (int i = 0; i < 64; ++i) t.push_back(float(rng.uniform() * 1.4 - 0.2));
    for (const auto& k : ramp.keys) t.push_back(float(k.first));
    t.push_back(std::nanf(""));
    std::vector<float> scaled(t.size());
    ev.evalScaled(t.data(), t.size(), 0.03, scaled.data());
    for (size_t i = 0; i < t.size(); ++i) {
      const double want = ramp.eval(double(t[i]));
      const double got = ev.eval(double(t[i]));
      ASSERT_TRUE(got == want || (std::isnan(got) && std::isnan(want))) << "trial " << trial << " x " << t[i];
      const float wantScaled = float(0.03 * want);
      ASSERT_TRUE(scaled[i] == wantScaled || (std::isnan(scaled[i]) && std::isnan(wantScaled)))
          << "trial " << trial << " x " << t[i];
    }
    if (ev.constant()) {
      for (float x : t) ASSERT_EQ(ev.eval(double(x)), ramp.eval(0.0)) << "trial " << trial;
    }
  }
}
