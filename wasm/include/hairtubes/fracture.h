// Voronoi fracture: splitting a big tube into K sub-tubes, each its own clump of hair (METHOD §10, paper §3).
//
// Pattern space. The §7 map carries a cross-section coordinate (r, θ) to c_k + r·(R_k(θ) − c_k), with R_k linear
// between the n ring samples. Write θ·n/2π = j + f and q(r, θ) = r·((1 − f)·e_j + f·e_{j+1}), e_j the vertices of
// the regular n-gon (cos 2πj/n, sin 2πj/n). On each wedge triangle (0, e_j, e_{j+1}) the map q → ring k is then
// affine, so a straight-edged polygon in the n-gon, split where it crosses the wedge rays, maps to an exact
// polygon on every ring. The cells are therefore Voronoi cells of the n-gon (convex: half-plane clipping), and
// they partition every ring exactly (vector areas add up). METHOD speaks of the unit disc; the n-gon is the
// same (r, θ) chart with straight wedge edges, which is what makes the partition exact (README, "Fracture").
//
// The defining cross-section. The Voronoi distance is measured as the cells would look on ring `section`
// (a fraction of the tube, 0 = root): the least-squares affine map A of the n-gon onto that ring (in the ring's
// plane) is applied to sites and n-gon before clipping, and the cells are mapped back by A⁻¹ — so a flat
// section gets cells that look round on it, not stretched.
#pragma once
#include <cstdint>
#include <vector>

#include "hairtubes/mesh.h"
#include "hairtubes/rings.h"
#include "hairtubes/strands.h"

namespace hairtubes {

struct FractureParams {
  bool enabled = false;
  int cells = 5;                   // K (≥ 1); 1 = one sub-tube equal to the tube
  std::vector<std::pair<int, int>> tubeCells;  // per-tube overrides (tube id, K), sorted by id
  uint64_t seed = 1;               // seeded random sites (stream mixed with the tube id)
  std::vector<Vec2> sites;         // user sites in the unit disc (x, y) = (r cos θ, r sin θ); empty = random
  double section = 0;              // which cross-section defines the pattern: 0 = root ring, 1 = tip ring
  double separation = 0.3;         // each sub-tube shrinks about its own centroid by separation·t along t
  double taper = 0.0;              // and by a further taper·t² toward its tip (1 = to a point)
};

// Cells for one tube: K for this tube id (override, else `cells`), never more than the hairs can fill.
int cellCountFor(const FractureParams& params, int tubeId);

// A 2-D point of pattern space (the n-gon) <-> cross-section coordinates (r, θ), θ ∈ [0, 2π).
Vec2 patternPoint(double r, double theta, int n);
void patternCoordinates(const Vec2& q, int n, double& r, double& theta);

// The K sites of a tube in pattern space (user sites mapped by patternPoint, or seeded random ones spread by
// best-candidate sampling), and their Voronoi cells clipped to the n-gon under the section metric (above):
// convex polygons, counter-clockwise, in pattern space, cell i around site i. Cells partition the n-gon.
struct CellPattern {
  int n = 0;                                  // ring points (the n-gon)
  std::vector<Vec2> sites;                    // K
  std::vector<std::vector<Vec2>> cells;       // K polygons
  int cellOf(const Vec2& q) const;            // index of the cell containing q (nearest site under the metric)
  Eigen::Matrix2d metric = Eigen::Matrix2d::Identity();  // A (2×2 linear part) of the section map
};
CellPattern makeCellPattern(const RingSet& rings, const FractureParams& params, int tubeId);

// The image of a pattern-space polygon on ring k: its edges split at the wedge rays, every vertex mapped by the
// §7 map. `pattern` receives the pattern-space point of each output vertex (parallel), when not null.
std::vector<Vec3> mapPolygonToRing(const std::vector<Vec2>& polygon, const Ring& ring, int n,
                                   std::vector<Vec2>* pattern = nullptr);

// One sub-tube: N rings of n points each (the cell's image on every ring, resampled uniformly in arc length
// from the image of the cell's first vertex, then separated/tapered), plus the pattern-space point of each
// ring-0 sample (for root attributes). Rings have no surface points (`where` empty).
struct SubTube {
  int cell = 0;
  RingSet rings;
  std::vector<Vec2> rootPattern;   // n
  double patternArea = 0;          // area of the cell in pattern space (its share of the hair)
};
std::vector<SubTube> buildSubTubes(const RingSet& rings, const CellPattern& pattern, const FractureParams& params);

// The strands of a fractured tube: hairsPerTube split over the sub-tubes by pattern area (largest remainder,
// every non-empty cell at least one), each sub-tube grown by buildStrands (no surface projection: sub-tube
// walls are not on the mesh), concatenated in cell order. Per strand: clump = cell, flags |= kStrandSubTube,
// r and θ the *parent* cross-section coordinate (so "distance from the medial axis" keeps its meaning), root
// UV and colour interpolated from the parent's outer strands at that (r, θ). axis/axisRadius are the parent's.
// An empty set when the tube cannot be fractured (see buildStrandsInto).
void buildFracturedStrandsInto(StrandSet& out, const PolyMesh& mesh, const RingSet& rings,
                               const StrandParams& strandParams, const FractureParams& params, int tubeId,
                               std::vector<SubTube>* subTubes = nullptr);

}  // namespace hairtubes
