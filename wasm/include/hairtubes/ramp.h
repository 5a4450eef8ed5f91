// Editable 1-D curves (density ramp, stray distribution, strength over t): control points on [0,1].
#pragma once
#include <utility>
#include <vector>

namespace hairtubes {

struct Ramp {
  enum class Interp { Linear, Smooth };  // Smooth: monotone cubic (Fritsch–Carlson), no overshoot
  std::vector<std::pair<double, double>> keys{{0.0, 1.0}, {1.0, 1.0}};  // (x, y), sorted by x, y ≥ 0
  Interp interp = Interp::Linear;

  // Value at x (clamped to the end keys outside their range).
  double eval(double x) const;
};

// Inverse-CDF sampler for radii in the unit disc under a density ramp ρ(r) (docs/method.md §7): r = C⁻¹(u) with
// C(r) = ∫₀ʳ ρ(s)·2s ds / C(1). A constant ramp gives r = √u. Tabulated once (`samples` steps), then
// inverted by binary search + linear interpolation.
class RadialSampler {
 public:
  explicit RadialSampler(const Ramp& density, int samples = 1024);
  double radius(double u) const;   // u in [0,1] -> r in [0,1]
  double cdf(double r) const;      // C(r), for tests
 private:
  std::vector<double> cdf_;        // C at r = i / (samples)
};

}  // namespace hairtubes
