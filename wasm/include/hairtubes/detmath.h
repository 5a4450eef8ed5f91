// Deterministic elementary functions for output geometry. libm's sin/cos/log differ in the last bit between
// glibc (native) and musl (wasm); strands must be byte-identical in both builds, so geometry that depends on an
// angle or a logarithm uses these instead: only +, −, ×, ÷ and frexp/ldexp, which IEEE 754 rounds exactly
// (with -ffp-contract=off, no fused multiply-adds). Accuracy: sin/cos within 1e-15 absolute, log within 5e-16 relative, on the ranges
// the core uses; not for |x| > 1e6 (the two-part π/2 reduction loses bits there).
#pragma once
#include <cmath>

namespace hairtubes::det {

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr double kTwoPi = 6.28318530717958647692528676655900577;

// sin and cos of x together (fdlibm's kernel polynomials on [−π/4, π/4] after a Cody–Waite reduction).
inline void sincos(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of π/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // π/2 − kPio2Hi
  if (!std::isfinite(x)) {
    s = c = x - x;  // NaN
    return;
  }
  const double k = std::floor(x * kTwoOverPi + 0.5);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;
  const double z = r * r;
  const double sr =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double cr =
      1.0 - 0.5 * z +
      z * z *
          (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const long long q = static_cast<long long>(k) & 3;
  switch (q) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

inline double sin(double x) {
  double s, c;
  sincos(x, s, c);
  return s;
}

inline double cos(double x) {
  double s, c;
  sincos(x, s, c);
  return c;
}

// Natural logarithm for x > 0 (x ≤ 0 gives −inf / NaN like std::log): log m + e·ln 2 with m ∈ [√½, √2) and
// log m = 2·atanh(f/(2+f)) by its odd series.
inline double log(double x) {
  if (!(x > 0)) return x == 0 ? -HUGE_VAL : std::nan("");
  if (!std::isfinite(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // x = m·2^e, m ∈ [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2;
    --e;
  }
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  const double series =
      1.0 + z * (1.0 / 3 + z * (1.0 / 5 + z * (1.0 / 7 + z * (1.0 / 9 + z * (1.0 / 11 + z * (1.0 / 13 + z * (1.0 / 15 + z * (1.0 / 17 + z * (1.0 / 19)))))))));
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  return (double(e) * kLn2Hi + 2.0 * s * series) + double(e) * kLn2Lo;
}

// atan2(y, x) in (−π, π] (0 for (0, 0)): atan of the smaller over the larger magnitude, reduced below
// tan(π/16) by two half-angle steps atan(z) = 2·atan(z / (1 + √(1+z²))) (sqrt is exactly rounded), then its
// odd series; the octant restored by π/2 − and π −. Accuracy within 2e-16·|result| + 4e-16.
inline double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax == 0 && ay == 0) return std::signbit(x) ? (std::signbit(y) ? -kPi : kPi) : (std::signbit(y) ? -0.0 : 0.0);
  if (std::isinf(ax) || std::isinf(ay)) {
    const double a = std::isinf(ax) && std::isinf(ay) ? 0.25 * kPi : (std::isinf(ay) ? 0.5 * kPi : 0.0);
    const double b = std::isinf(ax) && !std::isinf(ay) ? 0.0 : a;
    double r = std::signbit(x) ? kPi - b : b;
    return std::signbit(y) ? -r : r;
  }
  const bool swap = ay > ax;
  double z = swap ? ax / ay : ay / ax;  // in [0, 1]
  for (int k = 0; k < 2; ++k) z = z / (1.0 + std::sqrt(1.0 + z * z));
  const double z2 = z * z;
  double term = z, sum = 0;
  for (int k = 0; k < 13; ++k) {  // z ≤ tan(π/16) ≈ 0.199: the 13th term is below 1e-19
    sum += term / double(2 * k + 1);
    term *= -z2;
  }
  double a = 4.0 * sum;
  if (swap) a = 0.5 * kPi - a;
  if (std::signbit(x)) a = kPi - a;
  return std::signbit(y) ? -a : a;
}

}  // namespace hairtubes::det
