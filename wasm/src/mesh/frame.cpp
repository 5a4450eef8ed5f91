// The groom frame (frame.h): chosen from the bounding box of the finite input vertices.
#include "hairtubes/frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hairtubes/chunked.h"

namespace hairtubes {
namespace {

// Sizes in [2^-20, 2^20] keep scale 1: float32 strands and the cleaning tolerances are sound there.
constexpr int kScaleFreeExponent = 20;
// A centre within 16 sizes of the origin keeps origin 0: float32 then rounds a strand point by at most
// 16.5 · 2^-24 ≈ 1e-6 of the groom's size.
constexpr double kCentreFreeSizes = 16;

}  // namespace

GroomFrame chooseGroomFrame(const std::vector<Vec3>& positions) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  forChunks(positions.size(), [&](size_t i) {
    if (positions[i].allFinite()) lo = lo.cwiseMin(positions[i]), hi = hi.cwiseMax(positions[i]);
  });
  GroomFrame frame;
  if (!lo.allFinite()) return frame;
  // Halves first: hi − lo and lo + hi overflow for coordinates near the largest double.
  const Vec3 half = 0.5 * hi - 0.5 * lo, centre = 0.5 * lo + 0.5 * hi;
  const double halfSize = half.maxCoeff();
  if (!(halfSize > 0)) return frame;  // one point: nothing to groom, and nothing to gain
  // size = 2·halfSize is in [2^e, 2^(e+1)); 2^1024 is no double, so a size that large keeps a frame of up to 4.
  const int exponent = std::min(std::ilogb(halfSize) + 1, std::numeric_limits<double>::max_exponent - 1);
  if (std::abs(exponent) > kScaleFreeExponent) frame.scale = std::ldexp(1.0, exponent);
  if (centre.cwiseAbs().maxCoeff() > kCentreFreeSizes * 2 * halfSize) frame.origin = centre;
  return frame;
}

void moveIntoFrame(const GroomFrame& frame, std::vector<Vec3>& positions) {
  if (frame.identity()) return;
  for (Vec3& p : positions) p = (p - frame.origin) / frame.scale;  // the division is exact: a power of two
}

}  // namespace hairtubes
