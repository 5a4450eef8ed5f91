// Ramps (editable 1-D curves) and the inverse-CDF radial sampler of the density ramp (docs/method.md §7).
//
// Smooth ramps are monotone piecewise cubic Hermite curves (Fritsch & Carlson 1980, "Monotone piecewise
// cubic interpolation"). Tangents are the mean of the adjacent secants, zero at a local extremum, and
// limited to 3× the smaller adjacent secant: α, β ∈ [0, 3] is Fritsch–Carlson's sufficient box for
// monotonicity, and it is local, so eval needs no tangent table and no allocation (it sits in the
// per-point width loop of buildStrands).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "hairtubes/ramp.h"

namespace hairtubes {
namespace {

using Key = std::pair<double, double>;

// A lambda-like functor, not a function pointer, so the sorts and searches inline (eval is per point).
struct ByX {
  bool operator()(const Key& a, const Key& b) const { return a.first < b.first; }
};
constexpr ByX byX{};

bool sortedByX(const std::vector<Key>& keys) {
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first < keys[i - 1].first) return false;
  return true;
}

// Fritsch–Carlson tangent at key k of sorted keys (size ≥ 2). A zero-width interval is a step: it
// contributes no secant.
double tangentAt(const std::vector<Key>& keys, size_t k) {
  const size_t n = keys.size();
  bool hasL = false, hasR = false;
  double dl = 0, dr = 0;
  if (k > 0) {
    const double h = keys[k].first - keys[k - 1].first;
    if (h > 0) { hasL = true; dl = (keys[k].second - keys[k - 1].second) / h; }
  }
  if (k + 1 < n) {
    const double h = keys[k + 1].first - keys[k].first;
    if (h > 0) { hasR = true; dr = (keys[k + 1].second - keys[k].second) / h; }
  }
  if (hasL && hasR) {
    if (dl * dr <= 0) return 0;  // local extremum or flat: no overshoot
    const double m = 0.5 * (dl + dr);
    const double lim = 3.0 * std::min(std::fabs(dl), std::fabs(dr));
    return std::fabs(m) > lim ? (m > 0 ? lim : -lim) : m;
  }
  if (hasL) return dl;  // end key: one-sided secant (α or β = 1)
  if (hasR) return dr;
  return 0;
}

// The value at x in the segment [x0, x1] (x0 < x1): linear, or the Hermite cubic with tangents m0, m1. Shared by
// evalSorted and RampEvaluator, which must agree to the bit.
double segmentValue(double x, double x0, double x1, double y0, double y1, double m0, double m1, bool smooth) {
  const double h = x1 - x0;
  const double s = (x - x0) / h;
  if (!smooth) return y0 + (y1 - y0) * s;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  return h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1;
}

double evalSorted(const std::vector<Key>& keys, Ramp::Interp interp, double x) {
  if (keys.empty()) return 1.0;  // no curve: neutral multiplier
  if (!(x > keys.front().first)) return keys.front().second;  // also catches NaN x
  if (x >= keys.back().first) return keys.back().second;
  // Segment i with keys[i].x ≤ x < keys[i+1].x (so keys[i+1].x > keys[i].x).
  size_t i = 0;
  if (keys.size() <= 8) {
    while (keys[i + 1].first <= x) ++i;  // a few keys: a scan beats a binary search
  } else {
    i = size_t(std::upper_bound(keys.begin(), keys.end(), Key{x, 0.0}, byX) - keys.begin()) - 1;
  }
  const bool smooth = interp == Ramp::Interp::Smooth;
  return segmentValue(x, keys[i].first, keys[i + 1].first, keys[i].second, keys[i + 1].second,
                      smooth ? tangentAt(keys, i) : 0.0, smooth ? tangentAt(keys, i + 1) : 0.0, smooth);
}

}  // namespace

double Ramp::eval(double x) const {
  if (sortedByX(keys)) return evalSorted(keys, interp, x);
  std::vector<Key> sorted = keys;  // rare path: the UI keeps keys sorted
  std::stable_sort(sorted.begin(), sorted.end(), byX);
  return evalSorted(sorted, interp, x);
}

RampEvaluator::RampEvaluator(const Ramp& ramp) : smooth_(ramp.interp == Ramp::Interp::Smooth) {
  std::vector<Key> keys = ramp.keys;
  if (!sortedByX(keys)) std::stable_sort(keys.begin(), keys.end(), byX);  // as Ramp::eval sorts its copy
  x_.resize(keys.size());
  y_.resize(keys.size());
  m_.assign(keys.size(), 0.0);
  for (size_t k = 0; k < keys.size(); ++k) {
    x_[k] = keys[k].first;
    y_[k] = keys[k].second;
    if (smooth_ && keys.size() >= 2) m_[k] = tangentAt(keys, k);
  }
  // y0 + (y1 − y0)·s is y0 exactly when y1 = y0 (s is finite inside a segment); a smooth ramp's Hermite sum
  // need not round back to y0, so only a linear one is constant.
  constant_ = !smooth_ && !keys.empty() && std::isfinite(y_[0]);
  for (double y : y_) constant_ = constant_ && y == y_[0];
}

// evalSorted with the tangents looked up (the same segment search and segmentValue).
double RampEvaluator::eval(double x) const {
  const size_t n = x_.size();
  if (n == 0) return 1.0;
  if (!(x > x_[0])) return y_[0];
  if (x >= x_[n - 1]) return y_[n - 1];
  size_t i = 0;
  if (n <= 8) {
    while (x_[i + 1] <= x) ++i;
  } else {
    i = size_t(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1;
  }
  return segmentValue(x, x_[i], x_[i + 1], y_[i], y_[i + 1], m_[i], m_[i + 1], smooth_);
}

void RampEvaluator::evalScaled(const float* t, size_t n, double scale, float* out) const {
  if (smooth_ || x_.size() != 2 || !(x_[1] > x_[0])) {
    for (size_t i = 0; i < n; ++i) out[i] = float(scale * eval(double(t[i])));
    return;
  }
  // eval's three cases as selects (NaN fails x > x0, as in eval), so the loop vectorises.
  const double x0 = x_[0], x1 = x_[1], y0 = y_[0], y1 = y_[1], h = x1 - x0, dy = y1 - y0;
  if (h == 1) {  // keys at 0 and 1 (the default taper): dividing by 1 is exact, so it is left out
    for (size_t i = 0; i < n; ++i) {
      const double x = t[i];
      const double inside = y0 + dy * (x - x0);
      const double y = !(x > x0) ? y0 : (x >= x1 ? y1 : inside);
      out[i] = float(scale * y);
    }
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    const double x = t[i];
    const double inside = y0 + dy * ((x - x0) / h);
    const double y = !(x > x0) ? y0 : (x >= x1 ? y1 : inside);
    out[i] = float(scale * y);
  }
}

// C(r) tabulated at r_i = i / samples by integrating ρ(s)·2s (negative ρ treated as 0).
// Between nodes C is interpolated linearly in r² (the disc's area coordinate), which is exact for a
// constant ramp everywhere, including the first interval where C ∝ r² and linear-in-r inversion errs by
// ~1/(4·samples).
RadialSampler::RadialSampler(const Ramp& density, int samples) {
  const int m = std::max(samples, 1);
  cdf_.assign(size_t(m) + 1, 0.0);
  std::vector<Key> keys = density.keys;
  std::stable_sort(keys.begin(), keys.end(), byX);
  auto f = [&](double r) {
    const double rho = evalSorted(keys, density.interp, r);
    return (rho > 0 && std::isfinite(rho) ? rho : 0.0) * 2.0 * r;
  };
  // Simpson per step (exact for a piecewise-linear ρ with keys on the nodes): the trapezoid rule
  // overestimates C(1/samples) by 50 % for ρ(r) = r, visible as a 1.4e-4 radius error near the axis.
  double prev = f(0.0);
  for (int i = 1; i <= m; ++i) {
    const double cur = f(double(i) / m), mid = f((i - 0.5) / m);
    cdf_[size_t(i)] = cdf_[size_t(i) - 1] + (prev + 4.0 * mid + cur) / (6.0 * m);
    prev = cur;
  }
  const double total = cdf_.back();
  if (!(total > 0) || !std::isfinite(total)) {
    // ρ ≡ 0 (or garbage): fall back to uniform density, C = r².
    for (int i = 0; i <= m; ++i) {
      const double r = double(i) / m;
      cdf_[size_t(i)] = r * r;
    }
  } else {
    for (double& c : cdf_) c /= total;
  }
  cdf_.back() = 1.0;
}

double RadialSampler::cdf(double r) const {
  const int m = int(cdf_.size()) - 1;
  if (!(r > 0)) return 0;
  if (r >= 1) return 1;
  int i = std::min(int(r * m), m - 1);
  const double ra = double(i) / m, rb = double(i + 1) / m;
  const double w = (r * r - ra * ra) / (rb * rb - ra * ra);
  return cdf_[size_t(i)] + w * (cdf_[size_t(i) + 1] - cdf_[size_t(i)]);
}

double RadialSampler::radius(double u) const {
  size_t hint = cdf_.size() / 2;
  return radius(u, hint);
}

double RadialSampler::radius(double u, size_t& hint) const {
  const int m = int(cdf_.size()) - 1;
  if (!(u > 0)) return 0;  // also NaN
  if (u >= 1) return 1;
  // First node with C ≥ u (std::lower_bound's answer), walked to from the hint: C is non-decreasing, so the walk
  // ends on the same node, and the sunflower's u grow by 1/M, so it is a step or two (a binary search over 1,025
  // nodes was 4 % of a hairs-per-tube restyle). Flat stretches (ρ = 0) left of it have C < u: the interval is not flat.
  size_t b = std::min(hint, cdf_.size() - 1);
  while (b > 0 && cdf_[b - 1] >= u) --b;
  while (cdf_[b] < u) ++b;  // cdf_.back() = 1 > u stops it
  hint = b;
  if (b == 0) return 0;
  const size_t a = b - 1;
  const double ca = cdf_[a], cb = cdf_[b];
  const double ra = double(a) / m, rb = double(b) / m;
  const double w = cb > ca ? (u - ca) / (cb - ca) : 0.0;
  const double r2 = ra * ra + w * (rb * rb - ra * ra);
  return std::min(1.0, std::sqrt(std::max(0.0, r2)));
}

const RadialSampler& sharedRadialSampler(const Ramp& density) {
  struct Kept {
    Ramp ramp;
    RadialSampler sampler;
  };
  thread_local std::optional<Kept> kept;
  // Bitwise, so a NaN key or a zero of the other sign makes a table of its own rather than matching.
  const bool same = kept && kept->ramp.interp == density.interp && kept->ramp.keys.size() == density.keys.size() &&
                    (density.keys.empty() || std::memcmp(kept->ramp.keys.data(), density.keys.data(),
                                                         density.keys.size() * sizeof(density.keys[0])) == 0);
  if (!same) {
    kept.reset();  // a table that cannot be made leaves none behind
    kept.emplace(Kept{density, RadialSampler(density)});
  }
  return kept->sampler;
}

}  // namespace hairtubes
