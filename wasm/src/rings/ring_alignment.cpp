// Building blocks of the rings stage (docs/method.md §4 "N auto", §5 flat rings, §6 resampling and alignment):
// arc-length resampling, vector area, the best fractional cyclic shift, and the automatic ring count.
// Everything here uses only + − × ÷ and sqrt so native and wasm agree bit for bit.
#include <algorithm>
#include <cmath>

#include "hairtubes/rings.h"

namespace hairtubes {

const char* toString(Spacing s) {
  switch (s) {
    case Spacing::Arclength: return "arclength";
    case Spacing::Isovalue: return "isovalue";
  }
  return "unknown";
}

std::vector<Vec3> resampleClosed(const std::vector<Vec3>& loop, int n, double startOffset) {
  if (n <= 0 || loop.empty()) return {};
  const size_t m = loop.size();
  std::vector<double> cum(m + 1, 0.0);
  for (size_t i = 0; i < m; ++i) cum[i + 1] = cum[i] + (loop[(i + 1) % m] - loop[i]).norm();
  const double total = cum[m];
  if (!(total > 0)) return std::vector<Vec3>(size_t(n), loop[0]);
  std::vector<Vec3> out(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    double u = startOffset + double(j) / double(n);
    u -= std::floor(u);
    const double s = u * total;
    size_t seg = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    seg = seg == 0 ? 0 : std::min(seg - 1, m - 1);
    const double len = cum[seg + 1] - cum[seg];
    const double frac = len > 0 ? std::min(1.0, std::max(0.0, (s - cum[seg]) / len)) : 0.0;
    out[size_t(j)] = (1 - frac) * loop[seg] + frac * loop[(seg + 1) % m];
  }
  return out;
}

std::vector<Vec3> resampleOpenAsFlat(const std::vector<Vec3>& arc, int n) {
  // Out along the arc and back (§5): a closed polyline p0 … p_{m−1} … p1 of twice the arc's length.
  std::vector<Vec3> doubled(arc);
  for (size_t i = arc.size() >= 2 ? arc.size() - 2 : 0; i >= 1 && i < arc.size(); --i) doubled.push_back(arc[i]);
  return resampleClosed(doubled, n, 0);
}

Vec3 loopVectorArea(const std::vector<Vec3>& loop) {
  const size_t m = loop.size();
  if (m < 3) return Vec3::Zero();
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : loop) c += p;
  c /= double(m);
  Vec3 a = Vec3::Zero();
  for (size_t i = 0; i < m; ++i) a += (loop[i] - c).cross(loop[(i + 1) % m] - c);
  return 0.5 * a;
}

double bestCyclicShift(const std::vector<Vec3>& prev, const std::vector<Vec3>& next) {
  const size_t n = prev.size();
  if (n == 0 || next.size() != n) return 0;
  // Integer search over all n shifts. A shift stops once its partial sum reaches the best cost: the terms are
  // ≥ 0 and a rounded sum of them never decreases, so it could not have won (c < bestCost) anyway.
  size_t best = 0;
  double bestCost = 0;
  for (size_t s = 0; s < n; ++s) {
    double c = 0;
    size_t j = s;  // (i + s) mod n
    for (size_t i = 0; i < n && !(s > 0 && c >= bestCost); ++i) {
      c += (next[j] - prev[i]).squaredNorm();
      if (++j == n) j = 0;
    }
    if (s == 0 || c < bestCost) { best = s; bestCost = c; }
  }
  // Fractional refinement: with linear interpolation between samples the cost is exactly quadratic in the
  // fraction u on each interval [b, b+1], so minimise it in closed form on both intervals next to `best`.
  double shift = double(best);
  double shiftCost = bestCost;
  for (size_t b : {(best + n - 1) % n, best}) {
    double dd = 0, de = 0, ee = 0;
    size_t j = b, j1 = b + 1 == n ? 0 : b + 1;  // (i + b) mod n, (i + b + 1) mod n
    for (size_t i = 0; i < n; ++i, j = j1, j1 = j1 + 1 == n ? 0 : j1 + 1) {
      const Vec3 a = next[j], e = next[j1] - a, d = a - prev[i];
      dd += d.squaredNorm();
      de += d.dot(e);
      ee += e.squaredNorm();
    }
    if (!(ee > 0)) continue;
    const double u = std::min(1.0, std::max(0.0, -de / ee));
    const double c = dd + 2 * u * de + u * u * ee;
    if (c < shiftCost) { shiftCost = c; shift = double(b) + u; }
  }
  if (shift >= double(n)) shift -= double(n);
  return shift;
}

namespace {

// atan(x) for x ≥ 0 from + − × ÷ sqrt only (portable: the ring count must not depend on the libm).
double portableAtan(double x) {
  constexpr double kHalfPi = 1.57079632679489661923;
  if (x > 1) return kHalfPi - portableAtan(1 / x);
  // Two half-angle reductions, atan(x) = 2·atan(x / (1 + √(1+x²))), bring x below tan(π/16) ≈ 0.2.
  for (int k = 0; k < 2; ++k) x = x / (1 + std::sqrt(1 + x * x));
  const double x2 = x * x;
  double term = x, sum = 0;
  for (int k = 0; k < 12; ++k) {  // error < 0.2^25 / 25
    sum += term / double(2 * k + 1);
    term *= -x2;
  }
  return 4 * sum;
}

// Angle between two directions, 2·atan(|a−b| / |a+b|) for unit a, b (stable at 0 and π).
double portableAngle(Vec3 a, Vec3 b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0) || !(nb > 0)) return 0;
  a /= na;
  b /= nb;
  const double s = (a - b).norm(), c = (a + b).norm();
  if (!(c > 0)) return 3.14159265358979323846;
  return 2 * portableAtan(s / c);
}

}  // namespace

// Rule (README "Rings"): N = max(N_length, N_turn), clamped to [4, 256].
// - N_length = round(15 · length / meanCircumference): about 15 rings per circumference of length, a ring
//   every ~0.42 radii. The benchmark tube (length 4, radius 0.3, circumference ≈ 1.88) gets 32.
// - N_turn = ceil(total turning / maxTurnDegrees) + 1: no ring interval turns the medial path by more than
//   maxTurnDegrees (§4: N = 32 gives a 5-turn ringlet only ~6 rings per turn).
int autoRingCount(const std::vector<Vec3>& densePath, double meanCircumference, double maxTurnDegrees) {
  double length = 0, turning = 0;
  Vec3 prevDir = Vec3::Zero();
  for (size_t i = 0; i + 1 < densePath.size(); ++i) {
    const Vec3 d = densePath[i + 1] - densePath[i];
    const double len = d.norm();
    if (!(len > 0)) continue;
    length += len;
    if (prevDir.squaredNorm() > 0) turning += portableAngle(prevDir, d);
    prevDir = d;
  }
  double n = 4;
  if (meanCircumference > 0 && std::isfinite(length)) n = std::max(n, std::floor(15 * length / meanCircumference + 0.5));
  if (maxTurnDegrees > 0) {
    const double turnDeg = turning * (180 / 3.14159265358979323846);
    n = std::max(n, std::ceil(turnDeg / maxTurnDegrees) + 1);
  }
  if (!std::isfinite(n)) n = 4;
  return int(std::min(256.0, std::max(4.0, n)));
}

}  // namespace hairtubes
