// Repairs of a tube before its field (docs/method.md §1): small holes filled, so the field sees a simple tube.
#pragma once
#include <string>
#include <vector>

#include "hairtubes/mesh.h"

namespace hairtubes {

// Fills the small holes of a tube (the rule: repair.cpp, docs/method.md §1) with a fan from a new vertex at each
// hole's centroid, appended after the tube's own vertices (so `cleanVertex` covers only the first ones), and
// updates `topo`. Returns one warning per hole; none, and no change, for a tube without holes.
std::vector<std::string> fillSmallHoles(Tube& tube, Topology& topo);

}  // namespace hairtubes
