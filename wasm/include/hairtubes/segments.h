// Branching pieces as a tree of simple tube segments joined at junctions (docs/method.md §3b).
//
//   1. root      an open boundary loop (the widest; within 10 %: the one nearer the groom centre), else, for a
//                closed piece, the far end of a clearly dominant trunk, else the hub (a star: every spike a lock;
//                there the distance is taken in space from the hub's centre, which cuts each spike where it leaves)
//   2. distance  heat-method geodesic distance d from the root (geodesic.h): one pair of factorizations per
//                piece, no eigen solve; its level sets split exactly where the piece branches
//   3. Reeb tree the level sets at `bands` values cut the surface into band pieces; pieces adjacent across a level
//                form a graph, which for a genus-0 piece and a distance from one root is a tree. Short dead ends
//                (shorter than their base radius: a bump, a hub's far side) are absorbed, not locks.
//   4. segments  chains of pieces between junctions (pieces whose top splits into several). The surface is cut
//                exactly along the level curves that bound a junction, so every segment is a simple tube:
//                open at both ends (harmonic field between its end loops, as any open tube), or closed at its tip
//                (d itself, normalised, as the field)
//   5. strands   (junctions.cpp) at a junction, the trunk's last ring is divided into cells, one per branch, with
//                areas in proportion to the branches' cross-sections; each cell's strands continue into its branch
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/mesh.h"
#include "hairtubes/rings.h"
#include "hairtubes/status.h"
#include "hairtubes/strands.h"

namespace hairtubes {

struct TubeSegment {
  int id = 0;
  int parent = -1;               // the segment rootward of this one's junction; -1: it starts at the root
  std::vector<int> children;     // the segments past its tip junction; empty: it ends at a tip
  Tube piece;                    // its faces (cut along the junction levels), as a tube; id = the tube's id
  Topology topo;
  TubeField field;               // oriented: 0 at the rootward end, 1 at the tipward end
  double from = 0, to = 0;       // distance from the root (mesh units) at its rootward end, and its farthest
};

struct SegmentTree {
  std::vector<TubeSegment> segments;  // rootward before tipward: a parent's id is below its children's
  int junctions = 0;
  std::string root;                   // how the root was chosen: "open loop", "trunk end", "hub"
  std::vector<int32_t> vertexSegment; // per tube vertex: its segment, -1 in a junction or the hub
  Eigen::VectorXd distance;           // per tube vertex: d from the root (mesh units)
  std::vector<std::string> warnings;
};

// Does a failed field (or its rings) read as a piece whose level sets split (so segmentTube applies)? True when
// the piece has three or more boundary loops, or a level set had two or more closed loops (field.h's and
// rings.cpp's reasons).
bool looksBranching(const Topology& topo, const Status& failure);

// Segment one piece. `ops` must be buildOperators(tube.mesh, λ); `tieHint` breaks root ties (the groom's
// bounding-box centre, as orientField). `flip` roots the piece at its other candidate: the widest other open
// loop, or, closed, the hub instead of the trunk end (and the trunk end instead of the hub). Fails with a
// reason naming the tube: genus > 0 with branches (a level set merges), no junction and no simple-tube field.
Result<SegmentTree> segmentTube(const Tube& tube, const Topology& topo, const Operators& ops,
                                const FieldParams& fieldParams, const Vec3& tieHint, bool flip, int bands = 32);

// Rings of every segment (buildRings on its piece and field), N per segment in proportion to its length so
// that the longest root-to-tip path gets `params.isolines` rings (N auto: each segment's own auto count).
Result<std::vector<RingSet>> buildSegmentRings(const SegmentTree& tree, const RingParams& params);

// The strands of a branching tube, one set per tip (a root-to-tip path of segments: its own points per strand,
// its own medial axis for the style stage). Every root segment is a lock of hairsPerTube strands; at a
// junction a segment's strands are split over its children by their cross-section areas (largest remainder),
// so a segment's strand count is the sum of its children's. `segmentStrands` gets each segment's count.
// Per strand: r, θ of its root segment, root UV and colour from the root segment's ring 0, flags
// kStrandBranch, clump = its tip's index. Fails (never throws) on inconsistent rings or allocation failure.
struct BranchStrands {
  std::vector<StrandSet> paths;      // one per tip segment, in segment order
  std::vector<int> tipSegment;       // parallel: the tip segment of each path
  std::vector<int> segmentStrands;   // per segment
};
Status buildBranchStrands(const SegmentTree& tree, const std::vector<RingSet>& rings, const StrandParams& params,
                          int tubeId, BranchStrands& out);

// --- building blocks, exposed for tests ---

// Power cells of the unit n-gon (fracture.h's pattern space) around `sites` whose areas are `targets` (summing to
// the n-gon's area; each > 0): convex polygons, counter-clockwise, partitioning the n-gon, cell i around site i.
// Weights by Gauss–Seidel (each weight bisected to its cell's target, the others held; an area rises with its own
// weight): areas match to 1e-9 of the n-gon's area, or the best after 60 sweeps.
std::vector<std::vector<Vec2>> powerCells(const std::vector<Vec2>& sites, const std::vector<double>& targets, int n);

}  // namespace hairtubes
