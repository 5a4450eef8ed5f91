// Editable 1-D curves (density ramp, stray distribution, strength over t): control points on [0,1].
#pragma once
#include <cstddef>
#include <utility>
#include <vector>

namespace hairtubes {

struct Ramp {
  enum class Interp { Linear, Smooth };  // Smooth: monotone cubic (Fritsch–Carlson), no overshoot
  // (x, y), sorted by x, y ≥ 0; by default 1 everywhere. Made by a function, not an initializer list: GCC 12 warns
  // of the list's array as maybe uninitialized wherever a Ramp's construction is inlined (-Wmaybe-uninitialized).
  std::vector<std::pair<double, double>> keys = constantKeys(1.0);
  Interp interp = Interp::Linear;

  // Value at x (clamped to the end keys outside their range).
  double eval(double x) const;

  static std::vector<std::pair<double, double>> constantKeys(double y) {
    std::vector<std::pair<double, double>> k(2);
    k[0] = {0.0, y};
    k[1] = {1.0, y};
    return k;
  }
};

// A ramp prepared for many evaluations (a per-point loop): keys sorted and every key's tangent computed once.
// eval(x) is bit-identical to Ramp::eval(x) (the same operations in the same order), only without the sort
// check and the tangent work per call.
class RampEvaluator {
 public:
  explicit RampEvaluator(const Ramp& ramp);
  double eval(double x) const;
  // out[i] = float(scale · eval(t[i])) for n values: one ramp over a strand's points (the taper), with a
  // branch-free loop for the common two-key linear ramp.
  void evalScaled(const float* t, size_t n, double scale, float* out) const;
  // Constant over [0, 1]: a linear ramp whose keys all have one value (eval is then that value exactly).
  bool constant() const { return constant_; }

 private:
  std::vector<double> x_, y_, m_;  // per key: position, value, Fritsch–Carlson tangent
  bool smooth_ = false;
  bool constant_ = false;
};

// Inverse-CDF sampler for radii in the unit disc under a density ramp ρ(r) (docs/method.md §7): r = C⁻¹(u) with
// C(r) = ∫₀ʳ ρ(s)·2s ds / C(1). A constant ramp gives r = √u. Tabulated once (`samples` steps), then
// inverted by binary search + linear interpolation.
class RadialSampler {
 public:
  explicit RadialSampler(const Ramp& density, int samples = 1024);
  double radius(double u) const;   // u in [0,1] -> r in [0,1]
  // The same, its search started from `hint` and the node found left there: a run of nearby u (the sunflower's,
  // in order) finds each node in a step or two.
  double radius(double u, size_t& hint) const;
  double cdf(double r) const;      // C(r), for tests
 private:
  std::vector<double> cdf_;        // C at r = i / (samples)
};

// RadialSampler(density) as this thread last made it for a ramp with the same keys, bit for bit, and the same
// interpolation; else made now and kept instead. Every tube of a groom, and every cell of a fractured tube, samples
// the same ramp, and a table costs 2,049 ramp evaluations (a fracture restyle built 500). Valid until the thread's
// next call.
const RadialSampler& sharedRadialSampler(const Ramp& density);

}  // namespace hairtubes
