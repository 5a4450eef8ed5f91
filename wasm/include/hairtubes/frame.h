// The groom frame: the coordinates the core works in (docs/method.md §1, "The groom frame").
//
// A mesh far from the origin loses its strands to float32 (at 1e9 every point rounds to the same value), and a
// mesh at 1e200 or 1e-200 overflows or underflows squared lengths and areas. So the core moves the input into a
// frame first: frame = (world − origin) / scale, with origin the bounding-box centre and scale a power of two
// (exact in binary), and works and answers in it. Strand buffers, the cleaned mesh, debug layers and widths are
// all in the frame; `frame` in the stats says how to go back: world = origin + scale · frame, in double.
//
// The frame is the identity for every ordinary mesh (size within 2^±20 and the centre within 16 sizes of the
// origin), so such grooms are exactly what they were before the frame existed.
#pragma once
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

struct GroomFrame {
  Vec3 origin = Vec3::Zero();
  double scale = 1;  // a power of two
  bool identity() const { return scale == 1 && origin.isZero(0); }
};

// The frame for these positions (non-finite ones are ignored; none finite: the identity).
GroomFrame chooseGroomFrame(const std::vector<Vec3>& positions);

// positions ← (positions − origin) / scale, in place (non-finite ones stay non-finite).
void moveIntoFrame(const GroomFrame& frame, std::vector<Vec3>& positions);

}  // namespace hairtubes
