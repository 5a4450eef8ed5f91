// The groom session's state, internal to wasm/src/pipeline/: pipeline.cpp runs the stages and owns every write;
// the records, debug-layer and Matrix Market files only read it (through const Impl&, or in the debug layers
// their own output). Not a public header: JS and the CLI see pipeline.h only.
#pragma once
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hairtubes/frame.h"
#include "hairtubes/pipeline.h"
#include "hairtubes/segments.h"

namespace hairtubes {

struct Pipeline::Impl {
  struct TubeState {
    Tube tube;
    Topology topo;
    TubeReport report;
    uint64_t geometry = 0;

    std::string operatorsKey;
    Operators ops;
    std::string fieldKey;
    Result<TubeField> rawField;
    bool flippedKey = false;
    std::string ringsKey;
    Result<RingSet> rings;
    uint64_t ringsGeneration = 0;            // bumped whenever `rings` are built
    std::string strandsKey;
    StrandSet strands;                       // unstyled: styled when read (Impl::resolveSpan)
    uint64_t strandsGeneration = 0;          // bumped whenever `strands` (or a branching tube's paths) change
    std::vector<SubTube> subTubes;           // fracture (empty when off)
    std::vector<std::vector<Vec3>> cellOutlines;  // cells drawn on the pattern's cross-section
    std::string subTubesKey;                 // rings generation + fracture key both are made for ("" none)
    std::string styleKey;
    std::vector<StyleMemo> styleMemos;       // per strand set, kept across restyles (tagged strandsGeneration)
    size_t spanAt = 0;                       // its first strand set's PointSpan (the last assembly; groomed)
    std::vector<ExpansionMemo> expansionMemos;  // per strand set, kept across descriptions (the same tag)
    int strays = 0;                          // strays in the last styled buffers
    std::string geodesicKey;                 // field key + orientation of `geodesic`
    Eigen::VectorXd geodesic;                // per tube vertex (params.geodesic), empty when off or failed
    double geodesicMs = 0;

    // A branching piece (segments.h), when its field failed because its level sets split: the tree, each
    // segment's rings, and one strand set per tip (`strands` stays empty).
    bool branching = false;
    std::string treeKey;
    Result<SegmentTree> tree;
    std::string segmentRingsKey;
    Result<std::vector<RingSet>> segmentRings;
    std::string branchKey;
    BranchStrands branch;

    Status status;      // outcome of the last run
    // The oriented field the rings were built from: rawField's, or (fieldFallback) the next field the tube's
    // tests accept when rawField's rings failed at a level its 15-level test does not sample (ringsFromFallback,
    // docs/method.md §5); fallbackNote then says which rings failed and why.
    TubeField oriented;
    bool fieldFallback = false;
    std::string fallbackNote;
    StageTimes ms;
    bool groomed = false;

    // A field was computed for the current parameters (so its class, eigenvalues and source are known).
    bool fieldDecided() const { return rawField.ok() && !fieldKey.empty(); }
    // Every strand set of the tube: the tube's own, or a branching tube's one per tip.
    std::vector<const StrandSet*> strandSets() const {
      std::vector<const StrandSet*> out;
      if (!branching) return {&strands};
      for (const StrandSet& s : branch.paths) out.push_back(&s);
      return out;
    }
    size_t strandCount() const {
      size_t n = 0;
      for (const StrandSet* s : strandSets()) n += size_t(s->strands);
      return n;
    }
    size_t pointCount() const {
      size_t n = 0;
      for (const StrandSet* s : strandSets()) n += size_t(s->strands) * size_t(s->pointsPerStrand);
      return n;
    }

    // What the report and the stats call this tube: the class its field decided, else a guess from topology
    // alone (the report is available before any run). tube_class.cpp.
    TubeClass reportedClass() const;
  };

  // Field results survive mesh reloads (re-dropping a file, editing one tube): keyed by geometry + field params.
  struct FieldCacheEntry {
    Result<TubeField> field;
    uint64_t lastUse = 0;
  };

  GroomParams params;
  // The params' part of each stage's cache key: the same for every tube, so computed once per setParams.
  // fracture: the fracture params without the cell counts (fractureKey adds each tube's own).
  struct ParamKeys { std::string operators, field, rings, strands, fracture, style; } keys;
  void updateKeys();
  bool hasMesh = false;
  CleanMesh clean;
  std::vector<TubeState> tubes;
  // Clean vertex -> tube id. Pieces of a split non-manifold tube share clean vertices: the lowest id owns them
  // here (the viewer's vertexTube, field and geodesic layers); fieldJson lists every piece's copy.
  std::vector<int32_t> cleanVertexTube;
  Vec3 groomCenter = Vec3::Zero();
  // The coordinates everything is in (frame.h): the loaded mesh was moved into it.
  GroomFrame frame;
  // The root width in the frame (it is given in mesh units), at most the largest width the schema allows: a mesh
  // scaled into a frame from 1e-200 would otherwise get widths beyond float32.
  double frameRootWidth() const {
    return std::min(params.strands.rootWidth / frame.scale, findParam("rootWidth")->max);
  }
  // The strands params in the frame.
  StrandParams strandParams() const {
    StrandParams s = params.strands;
    s.rootWidth = frameRootWidth();
    s.perPointWidth = false;  // a set's widths are made when read (resolveSpan): 4 bytes a point fewer held
    return s;
  }
  std::vector<int> active;  // empty = all
  // Pipeline::setStyleDeferred; positionsDeferred: the last assembly was deferred, so the stats do not hash the
  // positions (a preview's run pays for no pass over them).
  bool styleDeferred = false, positionsDeferred = false;
  // The style's part of the styled group's key (t.styleKey): the style params, and the deferral.
  std::string styleBufferKey() const { return styleDeferred ? keys.style + "|deferred" : keys.style; }
  double loadMs = 0, buffersMs = 0, runMs = 0;

  // buffers: the offsets, tube, flags and clump as assembled; r, theta, rootUV and colour only when strandArrays()
  // or buffers() was read since (assembleAttributes: attributesAssembled; the sets hold them, and JS copies them
  // span by span), positions, t and width only when buffers() was (assemblePoints: pointsAssembled).
  StrandBuffers buffers;
  // The last assembly's strand sets in buffer order (Pipeline::pointSpan reads them): each set, its tube and its
  // index among the tube's sets (its style stream).
  struct SpanSource {
    const StrandSet* set = nullptr;
    TubeState* tube = nullptr;
    size_t k = 0;
  };
  std::vector<SpanSource> spanSources;
  // With the style on at the last assembly, a set's points are styled when they are read, one set at a time, into
  // `scratch` (its capacity kept: reading a groom allocates once, for its largest set): the core holds each set's
  // own points and never a styled copy of the groom (docs/method.md §11). The style is the assembly's, so a
  // setParams after it changes nothing read until the next run. Off: the spans are the sets' own arrays.
  struct AssembledStyle {
    bool on = false;
    bool lengthChange = false;  // strays that change length: t and width are styled too
    StyleParams style;
    uint64_t seed = 0;
    double rootWidth = 0;
    Ramp taper;
  } assembled;
  struct StyledScratch {
    std::vector<float> positions, t, width;  // width: styled (strays that change length), made from t before
    std::vector<uint32_t> flags, clump;  // what the style writes of the labels again (the buffers hold them)
    size_t span = SIZE_MAX;              // the set it holds (SIZE_MAX: none)
    bool explicitOnly = false;           // only the explicit strands' points are styled (a description's read)
    size_t first = 0, count = 0;         // the strands of the set it holds styled (a window: Pipeline::pointSpan)
    // The sets keep no widths (StrandParams::perPointWidth): set `widthSpan`'s, made from its t (strandWidths),
    // for its strands [widthFirst, widthFirst + widthCount).
    std::vector<float> ownWidth;
    size_t widthSpan = SIZE_MAX;
    size_t widthFirst = 0, widthCount = 0;
  } scratch;
  // Each set's box of positions (positionsBox), known once its points were read after the assembly.
  std::vector<std::array<float, 6>> spanBoxes;
  std::vector<char> spanBoxKnown;
  bool pointsAssembled = false;
  bool attributesAssembled = false;
  // The layout (groomed tubes and their strands generations) of the sets the spans point into: the attributes are
  // assembled from them only while the per-strand group holds that layout (after a deferred run that made new
  // strands they are as they were, like offsets and tube).
  std::string spanLayout;
  void assembleAttributes();  // pipeline.cpp: buffers.r, theta, rootUV and color from the sets
  // pipeline.cpp: set i's points, styled into `scratch` when the style is on (explicitOnly: only the strands a
  // description carries as points are exact; a full read of the same set styles it again); its width made from t
  // when `width` (else the span's width may be null), or kept from the style.
  // Strands [first, first + count) of the set only (count clipped; the span then starts at strand `first`): a
  // window styles and makes widths for those strands alone.
  PointSpan resolveSpan(size_t i, bool explicitOnly, bool width, size_t first = 0, size_t count = SIZE_MAX);
  void assemblePoints();  // pipeline.cpp: buffers.positions, t and width from the spans
  void dropPoints();      // pipeline.cpp: no spans (the sets they point into are gone), every group rewritten next
  // What each group of strand buffer arrays was last written from (rebuildBuffers rewrites a group only when its
  // key changes), and its version (Pipeline::bufferVersion).
  struct BufferGroup {
    std::string key;
    bool written = false;  // the arrays hold what `key` describes (an empty groom's key is "" too)
    uint32_t version = 0;
    bool holds(const std::string& now) const { return written && now == key; }
    bool refresh(const std::string& now) {
      if (written && now == key) return false;
      key = now;
      written = true;
      ++version;
      return true;
    }
    void invalidate() {
      written = false;
      ++version;
    }
  };
  BufferGroup positionsGroup, timesGroup, perStrandGroup;  // + flags, clump | t, width | per strand
  DebugLayers debug;
  bool buffersStale = true;
  // The per-groom debug layers are built when first read (Pipeline::debug), not with the buffers: a restyle or a
  // worker's one-tube run that nobody reads them after does not pay for them. debugStale: the state of the last
  // buffer assembly is not built into `debug` yet; debugHasGeodesic: params.geodesic at that assembly.
  bool debugStale = false;
  bool debugHasGeodesic = false;
  // The mesh's display layers are in `debug` (built on the first Pipeline::debug() after a load; vertexTube is
  // made at load, the page's debug window needs it without the rest).
  bool meshLayersBuilt = false;
  // The clean vertices the last rebuild gave a field, segment or geodesic value: the next one resets only these to
  // NaN (a worker rebuilds the layers once per tube, and filling the whole mesh's three was O(tubes × mesh)).
  std::vector<uint32_t> debugVertexWritten;
  StageCounters counters;

  std::map<std::string, FieldCacheEntry> fieldCache;
  uint64_t useClock = 0;

  bool isActive(int id) const {
    return active.empty() || std::binary_search(active.begin(), active.end(), id);
  }

  Status load(PolyMesh mesh, double parseMs);        // pipeline.cpp
  // pipeline.cpp. A tube is groomed in two steps, so the strand memory of the whole groom is known before any
  // strand is built: shapeTube (field and rings; a branching piece's segments and their rings, shapeBranching)
  // returns false when the tube's status is final, else strandTube builds its strands.
  bool shapeTube(TubeState& t);
  bool shapeBranching(TubeState& t);
  void strandTube(TubeState& t);
  void strandBranching(TubeState& t);
  struct StrandPlan { size_t strands = 0, pointsPerStrand = 0; };
  StrandPlan plannedStrands(const TubeState& t) const;  // a shaped tube's strands (a bound when branching)
  // params.limits.strandMemoryGB over the ready tubes, each with its planned strands or, given, `each`.
  Status checkStrandMemory(const std::vector<const TubeState*>& ready,
                           std::optional<StrandPlan> each = std::nullopt) const;
  // Why a tube is refused before its field is solved (non-finite, not orientable, over limits.tubeVertices), or
  // success: shapeTube's first test, and what the strand memory check before the fields leaves out.
  Status refusedBeforeField(const TubeState& t) const;
  Status releaseAfterOutOfMemory(size_t groomed, size_t total);  // drops every strand: the groom's error
  void updateGeodesic(TubeState& t);                 // pipeline.cpp
  void ensureOperators(TubeState& t);                // pipeline.cpp
  // pipeline.cpp: the field of `key` (cached in fieldCache), computed with `fieldParams` when not cached.
  Result<TubeField> cachedField(TubeState& t, const std::string& key, const FieldParams& fieldParams);
  // pipeline.cpp: rawField's rings failed; try the fields computeField accepts without the failed ones.
  void ringsFromFallback(TubeState& t, const std::string& fieldKey, bool flip, TubeField& oriented);
  void rebuildBuffers();                             // pipeline.cpp: strands + style; the debug layers go stale
  void buildMeshLayers();                            // debug_layers.cpp: the mesh's display layers (meshLayersBuilt)
  void rebuildDynamicDebug();                        // debug_layers.cpp: the per-groom layers (debugStale)
  void buildStaleDebug();                            // pipeline.cpp: rebuildDynamicDebug when debugStale
  void appendBranching(const TubeState& t, DebugLayers& d, std::vector<uint32_t>& written) const;  // debug_layers.cpp
};

}  // namespace hairtubes
