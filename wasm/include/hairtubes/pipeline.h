// The groom session: mesh → tubes → (L, M) → field → rings → strands → buffers, each stage cached per tube
// and recomputed only when its inputs change (docs/method.md: every stage is a pure function of its inputs).
//
// One long-lived Pipeline per worker; JS talks to it through JSON records and typed arrays only.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "hairtubes/expansion.h"
#include "hairtubes/field.h"
#include "hairtubes/fracture.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/mesh.h"
#include "hairtubes/params.h"
#include "hairtubes/rings.h"
#include "hairtubes/strands.h"
#include "hairtubes/style.h"

namespace hairtubes {

// 32-bit FNV-1a over bytes (the positions checksum shared by the CLI's --stats and window.hairtubes).
uint32_t fnv1a32(const void* data, size_t bytes);

// The box of points x, y, z: {min x, min y, min z, max x, max y, max z}; a NaN coordinate is left out of its axis,
// and no points give +inf … -inf. The app's worker sends it with each tube (web/core/positionsBox.ts, which computes
// the same box in JS): the viewer frames and culls the hair by it without a pass over the points.
std::array<float, 6> positionsBox(const std::vector<float>& xyz);

// The box of `points` points x, y, z (as positionsBox above).
std::array<float, 6> positionsBox(const float* xyz, size_t points);

// One strand set's points in the last run's buffers, in the core's own arrays (no copy): the set's own (style off)
// or, style on, the set styled when read into the pipeline's one scratch (Pipeline::pointSpan).
struct PointSpan {
  const float* positions = nullptr;  // points × 3
  const float* t = nullptr;          // points
  const float* width = nullptr;      // points, made from t when read (null when the read did not ask for them)
  size_t points = 0;
};

// One strand set's per-strand attributes in the last run's buffers, in the set's own arrays (no copy): what
// StrandBuffers' r, theta, rootUV and color concatenate (Pipeline::strandSpan).
struct StrandSpan {
  const float* r = nullptr;       // strands
  const float* theta = nullptr;   // strands
  const float* rootUV = nullptr;  // strands × 2
  const float* color = nullptr;   // strands × 3
  size_t strands = 0;
};

// The flat buffers that cross the worker boundary (docs/method.md §11). Strands of all groomed tubes, in tube order.
// positions, t and width are the concatenation of the strand sets' points (Pipeline::pointSpan), made when buffers()
// is first read after a run; r, theta, rootUV and color of their per-strand attributes (Pipeline::strandSpan), made
// when buffers() or strandArrays() is; the rest is kept as it is.
struct StrandBuffers {
  std::vector<float> positions;      // P × 3
  std::vector<uint32_t> offsets;     // S + 1 point offsets
  std::vector<uint32_t> tube;        // S
  std::vector<float> r, theta;       // S
  std::vector<uint32_t> flags;       // S
  std::vector<float> rootUV;         // S × 2
  std::vector<float> color;          // S × 3
  std::vector<uint32_t> clump;       // S: fracture cell · max(1, clump count) + clump (style.h)
  std::vector<float> t;              // P
  std::vector<float> width;          // P
};

// Layers for the viewer and the education mode.
struct DebugLayers {
  std::vector<float> meshPositions;     // clean vertices × 3
  std::vector<uint32_t> meshTriangles;  // fan triangulation of every clean face (display only)
  std::vector<uint32_t> meshEdges;      // polygon edges, pairs (wireframe without fan diagonals)
  std::vector<uint32_t> vertexTube;     // clean vertex -> tube id
  std::vector<float> field;             // clean vertex -> oriented field value, NaN where none
  std::vector<float> isolinePoints;     // traced isolines (before cleanup), polylines
  std::vector<uint32_t> isolineOffsets;
  std::vector<uint32_t> isolineFlags;   // per isoline: bit 0 closed, bit 1 kept as a ring (0: dropped, §5)
  std::vector<float> ringPoints;        // final rings, n points each
  std::vector<uint32_t> ringOffsets;
  std::vector<uint32_t> ringFlags;      // per ring: bit 0 interpolated (§5), bit 1 pole, bit 2 flat (card)
  std::vector<float> geodesic;          // clean vertex -> distance from its tube's root (params.geodesic), NaN
  std::vector<float> medialPoints;      // medial axes, one polyline per tube (per segment of a branching tube)
  std::vector<uint32_t> medialOffsets;
  // Voronoi fracture: each cell's outline on the cross-section that defines the pattern (closed polylines,
  // first point repeated), with its tube id; and every sub-tube's rings (n points each) with, per sub-tube,
  // [tube id, cell, first ring, ring count].
  std::vector<float> cellPoints;
  std::vector<uint32_t> cellOffsets;
  std::vector<uint32_t> cellTube;
  std::vector<float> subTubeRingPoints;
  std::vector<uint32_t> subTubeRingOffsets;
  std::vector<uint32_t> subTubeInfo;
  // Branching tubes (segments.h): clean vertex -> its segment, NaN in a junction, the hub or any other tube
  // (a float like `field`: the same per-vertex layer path in the viewer).
  std::vector<float> segment;
};

struct StageCounters {
  uint64_t loads = 0, operators = 0, eigenSolves = 0, fields = 0, rings = 0, strands = 0, styles = 0, buffers = 0;
};

// {"loads", "operators", "eigenSolves", "fields", "rings", "strands", "styles", "buffers"} (the stats' "counters").
// styles counts tubes styled (every buffer assembly styles every groomed tube).
std::string countersToJson(const StageCounters& counters);

struct StageTimes {  // milliseconds
  double operators = 0, field = 0, rings = 0, strands = 0, style = 0;
  double segments = 0;  // a branching tube's segmentation (segments.h): distance, tree and cut
};

class Pipeline {
 public:
  Pipeline();
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Replace the mesh. A parse error keeps the previous mesh and its caches.
  Status loadMesh(std::string_view bytes, std::string_view format);
  Status loadPolyMesh(PolyMesh mesh);

  // Replace the parameters; invalidates only the stages whose inputs changed. Params outside the schema's
  // ranges (params.h) are refused with InvalidArgument naming the key, and the current ones are kept.
  Status setParams(const GroomParams& params);
  const GroomParams& params() const;

  // Restrict grooming to these tube ids (a worker of a pool grooms its share); empty = all tubes.
  void setActiveTubes(std::vector<int> ids);

  // Deferred style (default off; stateful, like setActiveTubes): for a restyle that the page draws from the
  // expansion descriptions on the GPU. No run styles points (a set is styled when read, pointSpan); with it on, a
  // run also leaves the per-strand arrays (offsets, tube, r, theta, rootUV, color) as they were (they may be another
  // groom's), and statsJson() does not hash the positions: its "checksum" is "" (as statsJsonWithoutChecksum), so a
  // preview pays for neither. flags and clump are written as always, the points read are exact, and
  // describeExpansion gives the same words as after a full run. The next run with it off rewrites every array the
  // deferral left stale (the groups' buffer keys hold the deferral), and bufferVersion moves for every array a run
  // rewrites, deferred or not.
  void setStyleDeferred(bool deferred);

  // Bring every active tube up to date. Returns Ok when the groom ran, even if some tubes failed (their
  // statuses are in tubeStatuses() and stats); an error only when there is no mesh.
  Status run();

  size_t tubeCount() const;
  std::vector<Status> tubeStatuses() const;   // one per tube (Ok for groomed tubes)
  // The last run's strand buffers. Their positions, t and width are a copy of every pointSpan made on the first read
  // after a run (a second copy of the groom's points in memory): the app and the bench read the spans instead.
  const StrandBuffers& buffers() const;
  // The last run's strand sets in buffer order (one per strand set of each groomed tube), and set i's point count.
  size_t pointSpanCount() const;
  size_t pointSpanPoints(size_t i) const;
  // Set i's positions, t and width. Style off: the set's own arrays, written once by the strands stage, valid until
  // the next run or load. Style on: the set styled now, with the last run's style, into one scratch that holds one
  // set at a time (reading set i again right after costs nothing): valid until the next pointSpan, positionsBox,
  // describeExpansion, expansionWords, buffers() or stats read of another set, or the next run or load. So the
  // core holds the groom's points once, never a styled copy (docs/method.md §11). The sets keep no widths (a
  // width is a function of t, StrandParams::perPointWidth): the span's are made from its t into a scratch of one set
  // too, unless `width` is false (then the span's width may be null). An empty span past the end.
  PointSpan pointSpan(size_t i, bool width = true) const;
  // The points of strands [first, first + count) of set i only (count clipped to the set; empty past it): with the
  // style on, only those strands are styled (one part of a huge tube that a pool worker sends: its cost is the
  // part's). The same floats as those strands' in pointSpan(i). Valid as pointSpan's.
  PointSpan pointSpan(size_t i, size_t first, size_t count, bool width = true) const;
  // The box of every set's positions (positionsBox of their concatenation): from the sets read since the run, the
  // rest read (styled) now.
  std::array<float, 6> positionsBox() const;
  // buffers() without the points: its per-strand arrays, flags and clump, with no point concatenation made (its
  // positions, t and width are whatever the last buffers() read left); r, theta, rootUV and color are concatenated
  // from the sets on the first read after a run that rewrote them (12 MB for 400,000 strands the core otherwise
  // never holds twice). After a deferred run that made new strands they are as they were (empty if nobody read
  // them since the last full run), like offsets and tube: strandSpan has the new strands'.
  const StrandBuffers& strandArrays() const;
  // buffers() as the last run left it, with nothing made: its offsets, tube, flags and clump are the run's; its
  // points and r, theta, rootUV and color whatever the last buffers() or strandArrays() read left. A caller that
  // copies the attributes span by span (strandSpan) reads the rest here, and the core never concatenates them.
  const StrandBuffers& strandLabels() const;
  // Set i's r, theta, rootUV and color (the span pointSpan(i)'s strands), the set's own arrays: valid until the next
  // run or load. An empty span past the end.
  StrandSpan strandSpan(size_t i) const;
  // A counter per strand buffer that grows whenever run() rewrites that array (its content may have changed);
  // an array whose version is unchanged holds what it held, so a caller that copied it can keep its copy.
  // Names as in StrandBuffers; 0 for an unknown name. Positions, flags and clump change with the style; t and
  // width only when strands are rebuilt or strays change length (or a deferred run writes its explicit strands',
  // or the full run after it all again); the per-strand arrays (offsets, tube, r, theta, rootUV, color) only when
  // strands are rebuilt or the set of groomed tubes changes (never in a deferred run).
  uint32_t bufferVersion(std::string_view name) const;
  // The last run's debug layers, built on the first read after it (a run that nobody reads them after does not
  // pay for them); the layers a reference shows change when it is read again after the next run. The mesh's
  // display layers (meshPositions, meshTriangles, meshEdges) are built on the first debug() after a load.
  const DebugLayers& debug() const;
  // The same without building the mesh's display layers: they are as the last debug() left them (empty after a
  // load until one). A pool worker that never shows the mesh reads its tubes' layers here and never holds them
  // (12 MB for the benchmark groom, about 35 MB for a 690 k-vertex mesh).
  const DebugLayers& groomDebug() const;
  StageCounters counters() const;

  // The compact description of one groomed tube's strands after the last run (expansion.h): per strand set
  // (a branching tube has one per tip path, in buffer order), from which its strands expand to what buffers()
  // holds for them. Empty when the tube is not groomed in the last run.
  std::vector<TubeExpansion> describeExpansion(int tubeId) const;
  // The same packed as the binding hands it out, into `out` (replaced): the number of strand sets, then per set
  // its length in words and its packExpansion words; empty when the tube is not groomed in the last run. Written
  // straight into the words (describeExpansionWords), from what each set keeps between its descriptions.
  void expansionWords(int tubeId, std::vector<uint32_t>& out) const;

  // JSON records (schemas in the README).
  std::string reportJson() const;   // validation report: cleaning + per tube TubeReport + class
  std::string statsJson() const;    // per tube stats, totals, checksum (the CLI's --stats)
  // The same without hashing the positions ("checksum": ""): the hash is serial, ~4 cycles a byte (~200 ms for
  // 12.8 M points), so callers that hash elsewhere or not at all (the app's workers, the bench's restyles) skip it.
  std::string statsJsonWithoutChecksum() const;
  std::string fieldJson() const;    // per tube: file vertex indices and field values, eigenvalues

  // L (or M) of the whole clean mesh in Matrix Market format, plus the map file vertex -> row as JSON.
  std::string matrixMarket(bool mass) const;
  std::string fileVertexMapJson() const;

 private:
  std::string statsRecord(bool withChecksum) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hairtubes
