// Voronoi fracture: splitting a big tube into K sub-tubes, each its own clump of hair (docs/method.md §10, paper §3).
//
// Pattern space. The §7 map carries a cross-section coordinate (r, θ) to c_k + r·(R_k(θ) − c_k), with R_k linear
// between the n ring samples. Write θ·n/2π = j + f and q(r, θ) = r·((1 − f)·e_j + f·e_{j+1}), e_j the vertices of
// the regular n-gon (cos 2πj/n, sin 2πj/n). On each wedge triangle (0, e_j, e_{j+1}) the map q → ring k is then
// affine, so a straight-edged polygon in the n-gon, split where it crosses the wedge rays, maps to an exact
// polygon on every ring. The cells are therefore Voronoi cells of the n-gon (convex: half-plane clipping), and
// they partition every ring exactly (vector areas add up). A unit disc is the obvious chart (docs/method.md §10);
// the n-gon is the same (r, θ) chart with straight wedge edges, which is what makes the partition exact.
//
// The defining cross-section. The Voronoi distance is measured as the cells would look on ring `section`
// (a fraction of the tube, 0 = root): the least-squares affine map A of the n-gon onto that ring (in the ring's
// plane) is applied to sites and n-gon before clipping, and the cells are mapped back by A⁻¹ — so a flat
// section gets cells that look round on it, not stretched. (Equivalently: Voronoi distance |A(x − s)|, whose
// bisectors are still straight lines.) Pole rings are skipped for the nearest non-pole ring (rootward on a tie;
// patternRingIndex); a ring with no plane (a card) or a near-singular A gives the identity.
//
// Limitation. On an elliptic section the §7 map is only piecewise affine, so a cell's image kinks where its
// edges cross wedge rays, and buildStrands' straight blend from a sub-ring's centre can cut across a reflex
// kink: inner strands then leave their cell by up to ~0.75% of the minor radius at aspect 0.45, ~6% at 0.3 and
// ~20% at 0.15 (measured; round sections stay inside to float rounding). Outer strands never leave it.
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
  std::vector<Vec2> sites;         // user sites in the unit disc (x, y) = (r cos θ, r sin θ), clamped to it;
                                   // empty = random. When given they set K for every tube (first 256)
  double section = 0;              // which cross-section defines the pattern: 0 = root ring, 1 = tip ring
  double separation = 0.3;         // each sub-tube shrinks about its own centroid by separation·t along t
  double taper = 0.0;              // and by a further taper·t² toward its tip (1 = to a point)
};

// Cells for one tube: the number of user sites if any, else K for this tube id (override, else `cells`);
// clamped to [1, 256]. Cells the hairs cannot fill (hairsPerTube < K) simply get no strands.
int cellCountFor(const FractureParams& params, int tubeId);

// The ring that defines the pattern (its metric, and where the viewer draws the cells): round(section·(N−1)),
// section clamped to [0, 1] (NaN: 0), or the nearest ring that is not collapsed (a pole, or all points equal),
// rootward first on a tie; −1 when every ring is collapsed.
int patternRingIndex(const RingSet& rings, double section);

// A 2-D point of pattern space (the n-gon) <-> cross-section coordinates (r, θ), θ ∈ [0, 2π). Inverse of
// each other to ~1e-15; the origin is (0, 0). No libm trigonometry (det::sincos; wedges by cross products).
Vec2 patternPoint(double r, double theta, int n);
void patternCoordinates(const Vec2& q, int n, double& r, double& theta);

// The K sites of a tube in pattern space (user sites mapped by patternPoint, or seeded random ones spread by
// best-candidate sampling), and their Voronoi cells clipped to the n-gon under the section metric (above):
// convex polygons, counter-clockwise, in pattern space, cell i around site i. Cells partition the n-gon.
// Random sites: a seeded stream mixed with the tube id, 10 candidates per site. Coincident sites (closer than
// 1e-12 under the metric): the first keeps the cell, later ones get an empty polygon (no sub-tube, no hair,
// never returned by cellOf). Rings with fewer than 3 points: no sites, no cells.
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

// The fracture pattern for the viewer: each cell's image (mapPolygonToRing) on ring patternRingIndex, the ring
// that defined the cells, in cell order; cells with fewer than 3 corners are skipped. Empty when every ring is
// collapsed.
std::vector<std::vector<Vec3>> cellOutlinesOnSection(const RingSet& rings, const FractureParams& params, int tubeId);

// One sub-tube: N rings of n points each, plus the pattern-space point of each sample (for root attributes
// and the parent (r, θ)). The n samples are pattern points on the cell's boundary, chosen once per cell —
// uniform in arc length averaged over the rings, from the cell's first vertex, moved onto sharp reflex corners
// of the image — and ring k holds their §7 images on parent ring k: sample j is the same parent (r, θ) on
// every ring (no sliding), so rootPattern holds for every ring. Then each ring is scaled about its centroid by
// (1 − separation·t)(1 − taper·t²) (never below 0), t the arc-length fraction of the parent's ring centroid
// along its medial axis. Ring value/flat/pole are the parent's, centroid the mean of the n points,
// medialAxis the centroids; no surface points (`where` empty). Parent pole rings give collapsed sub-rings.
struct SubTube {
  int cell = 0;
  RingSet rings;
  std::vector<Vec2> rootPattern;   // n
  double patternArea = 0;          // area of the cell in pattern space (its share of the hair)
};
// Only cells with area get a sub-tube (SubTube::cell says which); empty when ring sizes differ from pattern.n.
std::vector<SubTube> buildSubTubes(const RingSet& rings, const CellPattern& pattern, const FractureParams& params);

// The strands of a fractured tube: hairsPerTube split over the sub-tubes by pattern area (largest remainder,
// ties by cell index; then every sub-tube left at 0 takes one from the largest share while hairs ≥ sub-tubes),
// each sub-tube grown by buildStrands (no surface projection: sub-tube walls are not on the mesh; its own
// inner-strand stream per cell), concatenated in cell order. Per strand: clump = cell, flags |= kStrandSubTube,
// r and θ the *parent* cross-section coordinate (so "distance from the medial axis" keeps its meaning), root
// UV and colour interpolated from the parent's outer strands at that (r, θ). axis/axisRadius are the parent's
// (from its unsmoothed ring points: byte-identical to buildStrands' without smoothing).
// Not enabled, K = 1, or fewer than two non-empty cells: exactly buildStrandsInto (clump 0, `subTubes`
// emptied). An empty set when the tube cannot be grown (see buildStrandsInto) or on allocation failure; never
// throws. `subTubes`, when not null, receives the sub-tubes (of the fractured path).
void buildFracturedStrandsInto(StrandSet& out, const PolyMesh& mesh, const RingSet& rings,
                               const StrandParams& strandParams, const FractureParams& params, int tubeId,
                               std::vector<SubTube>* subTubes = nullptr);

// The same strands grown in sub-tubes made before: `subTubes` is what buildFracturedStrandsInto left in its
// `subTubes` for these rings and fracture params (strand params may differ). Only the strands are grown, so a
// change of the hairs, the density ramp, jitter or seed keeps the cells.
void buildFracturedStrandsFrom(StrandSet& out, const PolyMesh& mesh, const RingSet& rings,
                               const StrandParams& strandParams, const FractureParams& params, int tubeId,
                               const std::vector<SubTube>& subTubes);

}  // namespace hairtubes
