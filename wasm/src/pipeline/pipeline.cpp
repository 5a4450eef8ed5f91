// The groom session (pipeline.h). Each tube carries its own chain of cached stages; a stage is recomputed only
// when the key of its inputs changes, so restyling (hairs, ramp, seed) never touches the eigen solve.
//
//   stage       key (the values of the parameters of that stage in the table, params.h: stageKey)
//   operators   geometry hash + operators params (λ)
//   field       operators key + field params        (kept across mesh reloads: a lookaside cache)
//   rings       rings params + this tube's root orientation
//   strands     strands params + this tube's fracture (its own cell count, so another tube's override is no change)
//   style       style params — the strands labelled (strays, clumps) while the buffers are assembled, a set's
//               points styled when it is read (Impl::resolveSpan; style off: the sets' own); a strands change
//               clears the labels' memo too
//
// This file runs the stages and keeps their caches; the state is declared in pipeline_state.h, which the
// records (records.cpp), debug layers (debug_layers.cpp) and Matrix Market output (matrix_market.cpp) read.
#include "hairtubes/pipeline.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>

#include "hairtubes/chunked.h"
#include "hairtubes/geodesic.h"
#include "hairtubes/io.h"
#include "hairtubes/manifold_split.h"
#include "hairtubes/repair.h"
#include "pipeline_state.h"

namespace hairtubes {

using nlohmann::json;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The style stage's random stream of a tube's strand set k: each tip path of a branching tube draws its own (path 0
// is the tube's own).
int styleStream(int tubeId, size_t k) {
  return k == 0 ? tubeId : int((uint32_t(tubeId) * 2654435761u ^ uint32_t(k)) & 0x7fffffffu);
}

// 64-bit words mixed one at a time (multiply, rotate, multiply; a splitmix64 finish): a cache key, never stored, so
// only its spread matters. A byte-at-a-time FNV-1a was 4 % of a load (9 MB on the benchmark groom).
uint64_t hashWords(const void* data, size_t bytes, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  auto mix = [&h](uint64_t w) {
    w *= 0x87C37B91114253D5ull;
    w = (w << 31) | (w >> 33);
    h ^= w * 0x4CF5AD432745937Full;
    h = ((h << 27) | (h >> 37)) * 5 + 0x52DCE729;
  };
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    mix(w);
  }
  uint64_t tail = 0;
  if (bytes > i) std::memcpy(&tail, p + i, bytes - i);  // (p may be null when bytes is 0)
  mix(tail ^ (uint64_t(bytes) << 56));
  h ^= h >> 30, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 27, h *= 0x94D049BB133111EBull, h ^= h >> 31;
  return h;
}

// Not inlined: called per tube, it is optimized after the first few in wasm (chunked.h).
[[gnu::noinline]] uint64_t geometryHash(const PolyMesh& m) {
  uint64_t h = hashWords(m.positions.data(), m.positions.size() * sizeof(Vec3), 0xcbf29ce484222325ull);
  h = hashWords(m.faceStart.data(), m.faceStart.size() * sizeof(uint32_t), h);
  return hashWords(m.faceVerts.data(), m.faceVerts.size() * sizeof(uint32_t), h);
}

// Stage cache keys, from the parameter table (params.h): a stage's key holds the values of its parameters (their
// text is computed once per setParams, Impl::updateKeys).
std::string operatorsKey(uint64_t geometry, const std::string& operatorsParams) {
  return std::to_string(geometry) + operatorsParams;
}

// Only what changes this tube's sub-tubes: its own cell count stands in for `cells` and `tubeCells`, so
// another tube's cell override leaves it alone. The rest is keys.fracture, built once per setParams: no JSON
// is built per tube (a json's destructor allocates, which is std::terminate when the heap is exhausted).
std::string fractureKey(const GroomParams& p, const std::string& fractureParams, int tubeId) {
  const int cells = cellCountFor(p.fracture, tubeId);
  if (!p.fracture.enabled || cells <= 1) return "off";
  return fractureParams + "#" + std::to_string(cells);
}

// Bytes of strand memory per point and per strand: a tube's strand buffers (positions, t and width) twice, the most a
// groom's points take (the core's sets keep positions and t, 16 bytes a point, and the concatenation buffers() makes
// when read is 20 more; the app's workers and the bench hold the sets, one set's scratch and the JS copy). Kept at two
// copies, an upper bound, so the limit refuses the same grooms in the core and in the page (web/core/budget.ts).
constexpr double kStrandBytesPerPoint = (3 + 1 + 1) * sizeof(float) * 2;
constexpr double kStrandBytesPerStrand = (2 + 2 + 3) * sizeof(float) * 2 + (1 + 1) * sizeof(uint32_t) * 2 +
                                         (1 + 1) * sizeof(uint32_t);  // r θ uv rgb, flags clump, offsets tube

// "9.4 GB", "120 MB", "3.2 kB" (decimal units, as the limit is given).
std::string bytesText(double bytes) {
  static const char* kUnits[] = {"bytes", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000 && u < 5) bytes /= 1000, ++u;
  char text[32];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : bytes < 10 ? "%.1f %s" : "%.0f %s", bytes, kUnits[u]);
  return text;
}

// 200000 → "200,000".
std::string countText(uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// While run() works: a failed allocation first releases this reserve (the new handler), then fails as it would
// have. The unwinding, the error and the stats after it then have room: nlohmann's json destructor allocates
// (its destroy() builds a stack), and an allocation failing in a destructor is std::terminate — the wasm abort
// of issue 12. One groom at a time (the handler is process-wide); spent() tells run() to stop at the next tube.
class MemoryReserve {
 public:
  MemoryReserve() : previous_(std::set_new_handler(nullptr)) {
    block_ = new (std::nothrow) char[kBytes];
    spent_ = false;
    std::set_new_handler(&release);
  }
  ~MemoryReserve() {
    std::set_new_handler(previous_);
    delete[] block_;
    block_ = nullptr;
  }
  MemoryReserve(const MemoryReserve&) = delete;
  MemoryReserve& operator=(const MemoryReserve&) = delete;
  static bool spent() { return spent_ || block_ == nullptr; }

 private:
  static constexpr size_t kBytes = size_t(16) << 20;
  static void release() {
    delete[] block_;
    block_ = nullptr;
    spent_ = true;
    throw std::bad_alloc();
  }
  static inline char* block_ = nullptr;
  static inline bool spent_ = false;
  std::new_handler previous_;
};

template <class T>
void append(std::vector<T>& dst, const std::vector<T>& src) {
  dst.insert(dst.end(), src.begin(), src.end());
}

// n elements of src into dst from index `at`, zeros for any src lacks (dst holds at + n).
template <class T>
void copyInto(std::vector<T>& dst, size_t at, const std::vector<T>& src, size_t n) {
  const size_t k = std::min(n, src.size());
  std::copy(src.begin(), src.begin() + ptrdiff_t(k), dst.begin() + ptrdiff_t(at));
  std::fill(dst.begin() + ptrdiff_t(at + k), dst.begin() + ptrdiff_t(at + n), T(0));
}

// A tube's UVs or vertex colours with a NaN or an infinity in them would reach the strands' rootUV and colour (and
// be exported as null): such an attribute is dropped for the whole tube, and the warning says so.
std::vector<std::string> dropNonFiniteAttributes(PolyMesh& mesh) {
  std::vector<std::string> warnings;
  size_t badUV = 0, badColor = 0;
  for (const Vec2& uv : mesh.cornerUV) badUV += uv.allFinite() ? 0 : 1;
  for (const Vec3& c : mesh.vertexColor) badColor += c.allFinite() ? 0 : 1;
  if (badUV > 0) {
    mesh.cornerUV.clear();
    warnings.push_back("UVs dropped: " + countText(badUV) + (badUV == 1 ? " corner has" : " corners have") +
                       " a non-finite UV");
  }
  if (badColor > 0) {
    mesh.vertexColor.clear();
    warnings.push_back("vertex colours dropped: " + countText(badColor) + (badColor == 1 ? " vertex has" : " vertices have") +
                       " a non-finite colour");
  }
  return warnings;
}

// Entries of the field lookaside cache (Impl::fieldCache), oldest use evicted first.
constexpr size_t kFieldCacheCapacity = 512;

// A set's points, S × P (none for a malformed one).
size_t setPoints(const StrandSet& s) { return size_t(std::max(0, s.strands)) * size_t(std::max(0, s.pointsPerStrand)); }

}  // namespace

Pipeline::Pipeline() : impl_(std::make_unique<Impl>()) { impl_->updateKeys(); }
Pipeline::~Pipeline() = default;

Status Pipeline::loadMesh(std::string_view bytes, std::string_view format) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<PolyMesh> parsed = readMesh(bytes, format);
  if (!parsed.ok()) return parsed.status;
  return impl_->load(std::move(parsed.value), msSince(t0));
}

Status Pipeline::loadPolyMesh(PolyMesh mesh) { return impl_->load(std::move(mesh), 0); }

Status Pipeline::Impl::load(PolyMesh mesh, double parseMs) {
  const auto t0 = std::chrono::steady_clock::now();
  const GroomFrame movedTo = chooseGroomFrame(mesh.positions);
  moveIntoFrame(movedTo, mesh.positions);
  Result<CleanMesh> cleaned = cleanMesh(mesh);
  if (!cleaned.ok()) return cleaned.status;
  clean = std::move(cleaned.value);
  frame = movedTo;
  const std::vector<LargeFace> large = triangulateLargeFaces(clean);  // before topology and operators
  std::vector<Tube> split = splitTubes(clean);
  warnLargeFaces(split, large);
  std::vector<Topology> topology;
  topology.reserve(split.size());
  for (const Tube& t : split) topology.push_back(analyzeTopology(t.mesh));
  // Non-manifold tubes become manifold pieces first; their extra pieces are numbered after all the tubes.
  split = splitNonManifoldTubes(std::move(split), &topology);
  tubes.clear();
  tubes.resize(split.size());
  cleanVertexTube.assign(clean.mesh.vertexCount(), -1);
  for (size_t i = 0; i < split.size(); ++i) {
    TubeState& t = tubes[i];
    t.tube = std::move(split[i]);
    t.topo = std::move(topology[i]);
    std::vector<std::string> repairs = fillSmallHoles(t.tube, t.topo);  // before the field: it sees a simple tube
    t.report = validateTube(t.tube, t.topo);
    append(t.report.warnings, repairs);
    append(t.report.warnings, dropNonFiniteAttributes(t.tube.mesh));
    t.geometry = geometryHash(t.tube.mesh);
    // A clean vertex where a non-manifold tube was split belongs to several pieces: the lowest id owns it.
    for (uint32_t c : t.tube.cleanVertex)
      if (cleanVertexTube[c] < 0) cleanVertexTube[c] = t.tube.id;
  }
  // The tubes carry their own UVs and colours; nothing reads the clean mesh's after the split (its corner UVs are
  // 14.6 MB of the benchmark groom's load).
  std::vector<Vec2>().swap(clean.mesh.cornerUV);
  std::vector<Vec3>().swap(clean.mesh.vertexColor);
  // Root ties are broken toward the groom's bounding-box centre (field.h): independent of tube order and of
  // how tubes are shared among workers, so every worker of a pool and the CLI choose the same roots.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  forChunks(clean.mesh.vertexCount(), [&](size_t v) {
    if (clean.nonFinite[v]) return;
    lo = lo.cwiseMin(clean.mesh.positions[v]);
    hi = hi.cwiseMax(clean.mesh.positions[v]);
  });
  groomCenter = (lo + hi).allFinite() ? Vec3(0.5 * (lo + hi)) : Vec3::Zero();
  hasMesh = true;
  active.clear();
  dropPoints();  // the spans pointed into the old tubes' strand sets
  buffersStale = true;
  counters.loads++;
  loadMs = parseMs + msSince(t0);
  // Every layer anew: the per-groom ones are empty until the next run, the mesh's display layers until read.
  debug = DebugLayers{};
  debug.vertexTube.assign(cleanVertexTube.begin(), cleanVertexTube.end());
  meshLayersBuilt = false;
  debugStale = false;
  return Status::success();
}

Status Pipeline::setParams(const GroomParams& params) {
  Status valid = validateParams(params);
  if (!valid.ok()) return valid;
  impl_->params = params;
  impl_->updateKeys();
  return valid;
}

void Pipeline::Impl::updateKeys() {
  keys.operators = stageKey(params, ParamStage::Operators);
  keys.field = stageKey(params, ParamStage::Field);
  keys.rings = stageKey(params, ParamStage::Rings);
  keys.strands = stageKey(params, ParamStage::Strands);
  GroomParams fracture;  // fractureKey adds each tube's own cell count
  fracture.fracture = params.fracture;
  fracture.fracture.cells = 0;
  fracture.fracture.tubeCells.clear();
  keys.fracture = stageKey(fracture, ParamStage::Fracture);
  // Style reads strands-stage inputs too (seed, width, taper), but a change of those rebuilds the strands,
  // which clears the style key.
  keys.style = params.style.active() ? stageKey(params, ParamStage::Style) : "off";
}

const GroomParams& Pipeline::params() const { return impl_->params; }

void Pipeline::setActiveTubes(std::vector<int> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids != impl_->active) impl_->buffersStale = true;
  impl_->active = std::move(ids);
}

void Pipeline::setStyleDeferred(bool deferred) { impl_->styleDeferred = deferred; }

bool Pipeline::Impl::shapeTube(TubeState& t) {
  using clock = std::chrono::steady_clock;
  const int id = t.tube.id;
  t.groomed = false;
  if (Status refused = refusedBeforeField(t); !refused.ok()) {
    t.status = refused;
    return false;
  }
  t.ms = StageTimes{};

  // (L, M): only needed when the field must be computed.
  const std::string fk = operatorsKey(t.geometry, keys.operators) + keys.field;
  if (fk != t.fieldKey) {
    t.rawField = cachedField(t, fk, params.field);
    t.fieldKey = fk;
    t.ringsKey.clear();
    t.fieldFallback = false;  // until the rings of this field say otherwise
  }
  if (!t.rawField.ok()) {
    if (looksBranching(t.topo, t.rawField.status)) return shapeBranching(t);
    t.branching = false;
    t.status = t.rawField.status;
    return false;
  }
  t.branching = false;

  const bool flip = params.flipAll != (params.flipTubes.count(id) > 0);
  TubeField oriented = orientField(t.rawField.value, groomCenter, flip);
  const std::string rk = keys.rings + (oriented.flipped ? "F" : "-");
  if (rk != t.ringsKey) {
    const auto t0 = clock::now();
    t.rings = buildRings(t.tube.mesh, oriented, params.rings);
    t.fieldFallback = false;
    t.fallbackNote.clear();
    if (!t.rings.ok() && t.rings.status.code == StatusCode::UnsupportedTopology &&
        t.rawField.value.tubeClass != TubeClass::Ring && !looksBranching(t.topo, t.rings.status))
      ringsFromFallback(t, fk, flip, oriented);
    t.ms.rings = msSince(t0);
    counters.rings++;
    t.ringsKey = rk;  // the same key again after a new field: `ringsGeneration` tells those rings apart
    t.ringsGeneration++;
    t.strandsKey.clear();
    t.oriented = std::move(oriented);  // kept while the rings are: a fallback's is not rawField's
  }
  if (!t.rings.ok() && looksBranching(t.topo, t.rings.status)) {
    // The field passed its 15-level test, but a denser level found a second loop: an arm x1 missed.
    return shapeBranching(t);
  }
  if (!t.rings.ok()) {
    t.status = t.rings.status;
    if (t.status.tube < 0) t.status.tube = id;
    return false;
  }
  return true;
}

void Pipeline::Impl::strandTube(TubeState& t) {
  if (t.branching) {
    strandBranching(t);
    return;
  }
  using clock = std::chrono::steady_clock;
  const int id = t.tube.id;
  const std::string fracture = fractureKey(params, keys.fracture, id);
  const std::string sk = keys.strands + fracture;
  if (sk != t.strandsKey) {
    const auto t0 = clock::now();
    // The cells depend on the rings and the fracture params only: a change of the hairs, the density ramp or
    // jitter grows new strands in the sub-tubes it has.
    const std::string cellsKey =
        fracture == "off" ? std::string() : std::to_string(t.ringsGeneration) + "|" + fracture;
    if (fracture == "off") {
      t.subTubes.clear();
      t.cellOutlines.clear();
      t.subTubesKey.clear();
      buildStrandsInto(t.strands, t.tube.mesh, t.rings.value, strandParams(), id);
    } else if (cellsKey == t.subTubesKey) {
      buildFracturedStrandsFrom(t.strands, t.tube.mesh, t.rings.value, strandParams(), params.fracture, id,
                                t.subTubes);
    } else {
      t.subTubesKey.clear();  // until both are made
      buildFracturedStrandsInto(t.strands, t.tube.mesh, t.rings.value, strandParams(), params.fracture, id,
                                &t.subTubes);
      t.cellOutlines = cellOutlinesOnSection(t.rings.value, params.fracture, id);
      // No sub-tubes (no hairs, or every site in one cell): nothing kept, the next build decides again.
      if (!t.subTubes.empty()) t.subTubesKey = cellsKey;
    }
    t.ms.strands = msSince(t0);
    counters.strands++;
    t.strandsGeneration++;
    buffersStale = true;
    if (t.strands.strands == 0) {  // buildStrands returns no strands only when it could not allocate them
      t.strandsKey.clear();
      t.status = Status::error(StatusCode::ResourceLimit,
                               "tube " + std::to_string(id) + ": out of memory building " +
                                   std::to_string(params.strands.hairsPerTube) + " strands; lower hairs per tube",
                               id);
      return;
    }
    t.strandsKey = sk;
    t.styleKey.clear();
  }
  if (styleBufferKey() != t.styleKey) buffersStale = true;  // styled while the buffers are assembled
  if (params.geodesic) updateGeodesic(t);
  t.status = Status::success();
  t.groomed = true;
}

Pipeline::Impl::StrandPlan Pipeline::Impl::plannedStrands(const TubeState& t) const {
  const int U = std::max(1, params.strands.upsample);
  const size_t S = size_t(std::max(0, params.strands.hairsPerTube));
  StrandPlan plan;
  if (!t.branching) {
    if (t.strandsKey == keys.strands + fractureKey(params, keys.fracture, t.tube.id))
      return {size_t(t.strands.strands), size_t(t.strands.pointsPerStrand)};  // built already
    const size_t N = t.rings.value.rings.size();
    if (N == 0) return plan;
    plan.strands = S;
    plan.pointsPerStrand = t.rings.value.periodic ? N * U : (N - 1) * U + 1;
    return plan;
  }
  if (t.branchKey == keys.strands) {
    for (const StrandSet& s : t.branch.paths) {
      plan.strands += size_t(s.strands);
      plan.pointsPerStrand = std::max(plan.pointsPerStrand, size_t(s.pointsPerStrand));
    }
    return plan;
  }
  // Not built yet: every root's hairs, each as long as the longest root-to-tip chain of segments (a bound).
  const std::vector<TubeSegment>& segments = t.tree.value.segments;
  const std::vector<RingSet>& rings = t.segmentRings.value;
  for (const TubeSegment& s : segments) {
    if (s.parent < 0) plan.strands += S;
    if (!s.children.empty()) continue;
    size_t chain = 0;
    for (int k = s.id; k >= 0 && size_t(k) < segments.size() && size_t(k) < rings.size(); k = segments[size_t(k)].parent)
      chain += rings[size_t(k)].rings.size();
    if (chain > 0) plan.pointsPerStrand = std::max(plan.pointsPerStrand, (chain - 1) * U + 1);
  }
  return plan;
}

Status Pipeline::Impl::refusedBeforeField(const TubeState& t) const {
  const int id = t.tube.id;
  if (t.tube.hasNonFinite)
    return Status::error(StatusCode::NonFinite,
                         "tube " + std::to_string(id) + ": non-finite (NaN or infinite) vertex coordinates", id);
  if (!t.topo.orientable)
    return Status::error(StatusCode::UnsupportedTopology,
                         "tube " + std::to_string(id) +
                             ": not an orientable surface (a Möbius strip or a Klein bottle): its windings cannot "
                             "agree, so it has no inside and outside to grow hair between",
                         id);
  const size_t vertices = t.tube.mesh.vertexCount();
  if (vertices > size_t(params.limits.tubeVertices))
    return Status::error(StatusCode::ResourceLimit,
                         "tube " + std::to_string(id) + ": " + countText(vertices) + " vertices; the limit is " +
                             countText(uint64_t(params.limits.tubeVertices)) +
                             " per tube (limits.tubeVertices) — decimate it or split it into tubes",
                         id);
  return Status::success();
}

Status Pipeline::Impl::checkStrandMemory(const std::vector<const TubeState*>& ready, std::optional<StrandPlan> each) const {
  double bytes = 0;
  size_t strands = 0, minPoints = std::numeric_limits<size_t>::max(), maxPoints = 0;
  for (const TubeState* t : ready) {
    const StrandPlan plan = each ? *each : plannedStrands(*t);
    bytes += double(plan.strands) * (double(plan.pointsPerStrand) * kStrandBytesPerPoint + kStrandBytesPerStrand);
    strands += plan.strands;
    minPoints = std::min(minPoints, plan.pointsPerStrand);
    maxPoints = std::max(maxPoints, plan.pointsPerStrand);
  }
  const double limit = params.limits.strandMemoryGB * 1e9;
  if (bytes <= limit) return Status::success();
  const std::string points = (minPoints == maxPoints ? "" : "up to ") + countText(maxPoints) + " points";
  const std::string hairs = strands == ready.size() * size_t(params.strands.hairsPerTube)
                                ? countText(uint64_t(params.strands.hairsPerTube)) + " hairs"
                                : countText(strands / std::max<size_t>(1, ready.size())) + " hairs on average";
  return Status::error(StatusCode::ResourceLimit,
                       "groom needs " + bytesText(bytes) + " of strand buffers (" + countText(ready.size()) +
                           (ready.size() == 1 ? " tube × " : " tubes × ") + hairs + " × " + points +
                           "); the limit is " + bytesText(limit) +
                           " (limits.strandMemory) — lower hairs per tube or isolines");
}

Status Pipeline::Impl::releaseAfterOutOfMemory(size_t groomed, size_t total) {
  // The strands are what filled the heap: all of them go (fields and rings stay cached), so the message, the
  // stats and the next run have room. Moving an empty set in frees without allocating.
  for (TubeState& t : tubes) {
    t.strands = StrandSet{};
    t.branch = BranchStrands{};
    t.subTubes = {};
    t.cellOutlines = {};
    t.subTubesKey.clear();
    t.strandsKey.clear();
    t.branchKey.clear();
    t.styleKey.clear();
    t.styleMemos = {};
    t.expansionMemos = {};
    if (isActive(t.tube.id) && (t.groomed || t.status.ok())) {
      t.groomed = false;
      t.status = Status::error(StatusCode::ResourceLimit,
                               "tube " + std::to_string(t.tube.id) + ": not groomed: the groom ran out of memory",
                               t.tube.id);
    }
  }
  dropPoints();
  buffersStale = true;
  return Status::error(StatusCode::ResourceLimit,
                       "out of memory after " + countText(groomed) + " of " + countText(total) +
                           " tubes; lower hairs per tube or isolines (or limits.strandMemory)");
}

Result<TubeField> Pipeline::Impl::cachedField(TubeState& t, const std::string& key, const FieldParams& fieldParams) {
  auto cached = fieldCache.find(key);
  if (cached != fieldCache.end()) {
    cached->second.lastUse = ++useClock;
    return cached->second.field;
  }
  ensureOperators(t);
  const auto t0 = std::chrono::steady_clock::now();
  Result<TubeField> field = computeField(t.tube, t.topo, t.ops, fieldParams);
  t.ms.field += msSince(t0);
  counters.fields++;
  if (!field.value.eigenvalues.empty()) counters.eigenSolves++;
  if (fieldCache.size() >= kFieldCacheCapacity) {
    auto oldest = std::min_element(fieldCache.begin(), fieldCache.end(), [](const auto& a, const auto& b) {
      return a.second.lastUse < b.second.lastUse;
    });
    fieldCache.erase(oldest);
  }
  fieldCache[key] = FieldCacheEntry{field, ++useClock};
  return field;
}

// rawField passed its 15-level test, but its rings failed at a level between those (a card's notched tip just
// below level 1, a UV field across a strip splitting near its root): the next field computeField accepts without
// the ones whose rings failed, at most three more (not for a ring tube: its periodic field has no alternatives). Each is cached under the field key and the sources left out: a
// pure function of the geometry, the field params and the rings params, so a tube's hair never depends on what
// was groomed before (links, native = wasm). On success `oriented` and t.rings are the fallback's.
void Pipeline::Impl::ringsFromFallback(TubeState& t, const std::string& fieldKey, bool flip, TubeField& oriented) {
  constexpr int kFallbacks = 3;
  FieldParams fieldParams = params.field;
  std::string key = fieldKey;
  std::string failures;
  const Status first = t.rings.status;
  std::string failedSource = t.rawField.value.source;
  Status failed = first;
  for (int k = 0; k < kFallbacks; ++k) {
    fieldParams.excluded.push_back(failedSource);
    key += "|not " + failedSource;
    failures += (failures.empty() ? "" : "; ") + failedSource + ": " + failed.message;
    Result<TubeField> next = cachedField(t, key, fieldParams);
    const auto& left = fieldParams.excluded;
    if (!next.ok() || std::find(left.begin(), left.end(), next.value.source) != left.end()) break;
    TubeField candidate = orientField(next.value, groomCenter, flip);
    Result<RingSet> rings = buildRings(t.tube.mesh, candidate, params.rings);
    counters.rings++;
    if (rings.ok()) {
      t.rings = std::move(rings);
      oriented = std::move(candidate);
      t.fieldFallback = true;
      t.fallbackNote = "tube " + std::to_string(t.tube.id) + ": field " + oriented.source +
                       ", as the rings of the tube's first field failed (" + failures + ")";
      return;
    }
    failedSource = candidate.source;
    failed = rings.status;
  }
  t.rings = Result<RingSet>::failure(first);  // the first field's reason: the one the tube is known by
}

void Pipeline::Impl::ensureOperators(TubeState& t) {
  const std::string ok = operatorsKey(t.geometry, keys.operators);
  if (ok == t.operatorsKey) return;  // a field from the lookaside cache skipped the operators
  const auto t0 = std::chrono::steady_clock::now();
  t.ops = buildOperators(t.tube.mesh, params.field.lambda);
  t.operatorsKey = ok;
  t.ms.operators += msSince(t0);
  counters.operators++;
}

// A piece whose level sets split (segments.h): segmented once per field key and root choice, each segment's
// rings per rings key, the strands of every root-to-tip path per strands key.
bool Pipeline::Impl::shapeBranching(TubeState& t) {
  using clock = std::chrono::steady_clock;
  const int id = t.tube.id;
  t.branching = true;
  const bool flip = params.flipAll != (params.flipTubes.count(id) > 0);
  const std::string tk = t.fieldKey + (flip ? "F" : "-");
  if (tk != t.treeKey) {
    ensureOperators(t);
    const auto t0 = clock::now();
    t.tree = segmentTube(t.tube, t.topo, t.ops, params.field, groomCenter, flip);
    t.ms.segments = msSince(t0);
    t.treeKey = tk;
    t.segmentRingsKey.clear();
  }
  if (!t.tree.ok()) {
    t.status = t.tree.status;
    return false;
  }
  if (keys.rings != t.segmentRingsKey) {
    const auto t0 = clock::now();
    t.segmentRings = buildSegmentRings(t.tree.value, params.rings);
    t.ms.rings = msSince(t0);
    counters.rings++;
    t.segmentRingsKey = keys.rings;
    t.branchKey.clear();
  }
  if (!t.segmentRings.ok()) {
    t.status = t.segmentRings.status;
    return false;
  }
  return true;
}

void Pipeline::Impl::strandBranching(TubeState& t) {
  const int id = t.tube.id;
  if (keys.strands != t.branchKey) {
    const auto t0 = std::chrono::steady_clock::now();
    Status built = buildBranchStrands(t.tree.value, t.segmentRings.value, strandParams(), id, t.branch);
    t.ms.strands = msSince(t0);
    counters.strands++;
    t.strandsGeneration++;
    buffersStale = true;
    if (!built.ok()) {
      t.branchKey.clear();
      t.status = built;
      return;
    }
    t.branchKey = keys.strands;
    t.styleKey.clear();
  }
  if (styleBufferKey() != t.styleKey) buffersStale = true;
  t.status = Status::success();
  t.groomed = true;
}

void Pipeline::Impl::updateGeodesic(TubeState& t) {
  const std::string key = t.fieldKey + t.oriented.source + (t.oriented.flipped ? "F" : "-");
  if (key == t.geodesicKey) return;
  const auto t0 = std::chrono::steady_clock::now();
  ensureOperators(t);
  Result<Eigen::VectorXd> g = geodesicFromRoot(t.tube.mesh, t.topo, t.ops, t.oriented.values);
  t.geodesic = g.ok() ? std::move(g.value) : Eigen::VectorXd();
  t.geodesicKey = key;
  t.geodesicMs = msSince(t0);
  buffersStale = true;  // the debug layers are rebuilt with the buffers
}

Status Pipeline::run() {
  Impl& m = *impl_;
  if (!m.hasMesh) return Status::error(StatusCode::EmptyMesh, "no mesh loaded");
  const auto t0 = std::chrono::steady_clock::now();
  const MemoryReserve reserve;
  // A tube's failure is its status; an exception here is a bug, except std::bad_alloc (then the whole groom).
  auto guard = [&](Impl::TubeState& t, auto&& step) -> bool {
    try {
      step();
      return !MemoryReserve::spent();
    } catch (const std::bad_alloc&) {
      return false;
    } catch (const std::exception& e) {
      t.status = Status::error(StatusCode::Internal, "tube " + std::to_string(t.tube.id) + ": " + e.what(), t.tube.id);
      t.groomed = false;
      return true;
    }
  };
  // 1. Field and rings of every active tube, 2. the strand memory they will need, checked against the limit
  // before any strand is allocated, 3. the strands.
  // The strand memory limit is every counted tube's status when the groom is over it.
  auto refuse = [&](const Status& limit, const std::vector<Impl::TubeState*>& counted) {
    for (Impl::TubeState* t : counted) {
      t->status = limit;
      t->status.tube = t->tube.id;
      t->groomed = false;
    }
    m.buffersStale = true;
    return limit;
  };
  // With N a number, checked before any field: each tube that can groom is taken to groom N rings, what the check
  // after the rings finds for a non-branching tube. 100,000 pieces at 4,000 hairs are then refused in a load's
  // time, not after 100,000 field solves. With N "auto" it comes from each field: only the check after the rings.
  if (!m.params.rings.autoIsolines) {
    const size_t U = size_t(std::max(1, m.params.strands.upsample)), N = size_t(std::max(1, m.params.rings.isolines));
    std::vector<Impl::TubeState*> canGroom;
    for (Impl::TubeState& t : m.tubes)
      if (m.isActive(t.tube.id) && m.refusedBeforeField(t).ok()) canGroom.push_back(&t);
    const Impl::StrandPlan each{size_t(std::max(0, m.params.strands.hairsPerTube)), (N - 1) * U + 1};
    if (Status limit = m.checkStrandMemory({canGroom.begin(), canGroom.end()}, each); !limit.ok())
      return refuse(limit, canGroom);
  }
  std::vector<Impl::TubeState*> ready;
  std::vector<char> was(m.tubes.size(), 0);
  size_t active = 0, groomed = 0;
  for (const Impl::TubeState& t : m.tubes) active += m.isActive(t.tube.id);
  for (size_t i = 0; i < m.tubes.size(); ++i) {
    Impl::TubeState& t = m.tubes[i];
    if (!m.isActive(t.tube.id)) {
      if (t.groomed) m.buffersStale = true;
      t.groomed = false;
      continue;
    }
    was[i] = t.groomed;
    bool shaped = false;
    if (!guard(t, [&] { shaped = m.shapeTube(t); })) return m.releaseAfterOutOfMemory(0, active);
    if (shaped) ready.push_back(&t);
  }
  if (Status limit = m.checkStrandMemory({ready.begin(), ready.end()}); !limit.ok()) return refuse(limit, ready);
  for (Impl::TubeState* t : ready) {
    if (!guard(*t, [&] { m.strandTube(*t); })) return m.releaseAfterOutOfMemory(groomed, ready.size());
    groomed += t->groomed;
  }
  for (size_t i = 0; i < m.tubes.size(); ++i)
    if (m.isActive(m.tubes[i].tube.id) && bool(was[i]) != m.tubes[i].groomed) m.buffersStale = true;
  if (m.params.geodesic != m.debugHasGeodesic) m.buffersStale = true;
  if (m.buffersStale) {
    const auto tb = std::chrono::steady_clock::now();
    try {
      m.rebuildBuffers();
    } catch (const std::bad_alloc&) {
      return m.releaseAfterOutOfMemory(groomed, ready.size());
    }
    if (MemoryReserve::spent()) return m.releaseAfterOutOfMemory(groomed, ready.size());
    m.buffersMs = msSince(tb);
    m.counters.buffers++;
    m.buffersStale = false;
  } else {
    m.buffersMs = 0;
  }
  m.runMs = msSince(t0);
  return Status::success();
}

void Pipeline::Impl::rebuildBuffers() {
  // The points are written once, by the strands stage into each set; with the style on they are styled when read
  // (resolveSpan), a set at a time, and never held styled here; never concatenated either (buffers() does that when
  // a caller wants it). This assembly labels the strands (strays, clumps: flags and clump) and concatenates the
  // per-strand arrays: resized, never cleared, written by index, so a restyle of the same size neither zero-fills
  // nor page-faults them anew. A group of arrays is rewritten only when what it is made of changed (BufferGroup): a
  // frizz restyle writes the labels and moves the positions' version, not t, width or the per-strand arrays.
  StrandBuffers& b = buffers;
  size_t strands = 0, sets = 0;
  std::string layout;  // the groomed tubes and the strands each one has
  for (const TubeState& t : tubes) {
    if (!t.groomed) continue;
    strands += t.strandCount();
    sets += t.strandSets().size();
    layout += std::to_string(t.tube.id) + ":" + std::to_string(t.strandsGeneration) + ",";
  }
  const std::string stk = styleBufferKey();
  const bool styleOn = params.style.active();
  // t and width differ from the strands' own only on strays that change length (style.h).
  const bool lengthChange = params.style.strays.percent > 0 && params.style.strays.length != 0;
  const std::string timesKey = layout + "|" + (lengthChange ? keys.style : "plain");
  const bool writePositions = positionsGroup.refresh(layout + "|" + stk);
  // A deferred run writes t and width only for the explicit strands (the description's), unless they are exact
  // already: its key then names the style and the deferral (it holds what it holds for those strands only), so
  // a full run, or a deferred one of another style, writes them again. It leaves the per-strand arrays as they
  // are (their key still names what they hold).
  // (t and width are the sets' own, or styled when read: the group's key and version say what a read gives.)
  if (!styleDeferred)
    timesGroup.refresh(timesKey);
  else if (!timesGroup.holds(timesKey))
    timesGroup.refresh(layout + "|" + stk + "|explicit");
  const bool writePerStrand = !styleDeferred && perStrandGroup.refresh(layout);
  spanLayout = layout;
  if (writePositions) {  // flags and clump (stray and clump labels) with the positions' version
    positionsDeferred = styleDeferred;
    b.flags.resize(strands);
    b.clump.resize(strands);
  }
  if (writePerStrand) {
    attributesAssembled = false;  // the sets' r, θ, root UV and colour: read span by span, concatenated when asked
    b.tube.resize(strands);
    b.offsets.resize(strands + 1);
    b.offsets[0] = 0;
  }
  assembled.on = styleOn;
  assembled.lengthChange = styleOn && lengthChange;
  assembled.style = params.style;
  assembled.seed = params.strands.seed;
  assembled.rootWidth = frameRootWidth();
  assembled.taper = params.strands.taper;
  spanSources.assign(sets, SpanSource{});
  spanBoxKnown.assign(sets, 0);
  spanBoxes.resize(sets);
  scratch.span = SIZE_MAX;
  scratch.widthSpan = SIZE_MAX;
  pointsAssembled = false;
  size_t strandAt = 0, pointAt = 0, setAt = 0;
  for (TubeState& t : tubes) {
    if (!t.groomed) continue;  // its memos stay: they name the strands they were made from
    const auto t0 = std::chrono::steady_clock::now();
    t.styleKey = stk;
    t.spanAt = setAt;
    const std::vector<const StrandSet*> sets = t.strandSets();
    if (writePositions) {
      t.strays = 0;
      t.styleMemos.resize(sets.size());
    }
    for (size_t k = 0; k < sets.size(); ++k, ++setAt) {
      const StrandSet& s = *sets[k];
      const size_t S = size_t(s.strands), P = size_t(s.pointsPerStrand);
      spanSources[setAt] = SpanSource{&s, &t, k};
      if (styleOn && writePositions) {
        // The labels now (the stats count the strays, the buffers carry them); the points when read.
        StrandOutput out;
        out.labelsOnly = true;
        out.flags = b.flags.data() + strandAt;
        out.clump = b.clump.data() + strandAt;
        out.keep = &t.styleMemos[k];  // kept across restyles: the read's styling and describeExpansion reuse it
        out.set = t.strandsGeneration;
        styleStrandsInto(s, params.style, params.strands.seed, styleStream(t.tube.id, k), frameRootWidth(),
                         params.strands.taper, out);
        for (size_t i = 0; i < S; ++i) t.strays += (out.flags[i] & kStrandStray) ? 1 : 0;
      } else if (writePositions) {
        // Style off: the points are the set's own; the labels are its own too (no strays, one clump per cell).
        copyInto(b.flags, strandAt, s.flags, S);
        copyInto(b.clump, strandAt, s.clump, S);
        StyleMemo& memo = t.styleMemos[k];
        if (memo.set != t.strandsGeneration) memo.clear(), memo.set = t.strandsGeneration;
        memo.releaseStrays();
      }
      if (writePerStrand) {
        std::fill(b.tube.begin() + ptrdiff_t(strandAt), b.tube.begin() + ptrdiff_t(strandAt + S),
                  uint32_t(t.tube.id));
        for (size_t i = 0; i < S; ++i) b.offsets[strandAt + i + 1] = uint32_t(pointAt + (i + 1) * P);
      }
      strandAt += S;
      pointAt += S * P;
    }
    if (writePositions) {
      t.ms.style = msSince(t0);
      counters.styles++;
    }
  }

  // The debug layers (field values, isolines, rings, fracture outlines, ...) of this state: built when read.
  debugStale = true;
  debugHasGeodesic = params.geodesic;
}

PointSpan Pipeline::Impl::resolveSpan(size_t i, bool explicitOnly, bool width, size_t first, size_t count) {
  const SpanSource& src = spanSources[i];
  const StrandSet& s = *src.set;
  const size_t S = size_t(std::max(0, s.strands)), SP = setPoints(s);
  const size_t P = S > 0 ? SP / S : 0;
  // The window (a description's read is always of the whole set): its strands and points within the set's.
  if (explicitOnly) first = 0, count = S;
  first = std::min(first, S);
  count = std::min(count, S - first);
  const size_t at = first * P, points = count * P;
  const bool whole = first == 0 && count == S;
  // Grown, never shrunk: a restyle reads into memory the last one touched.
  auto atLeast = [](auto& v, size_t n) {
    if (v.size() < n) v.resize(n);
  };
  // The set's own widths of the window, made from its own t (strandWidths: what the strands stage would have
  // written) into `out` (the set's layout: the window's at its own place).
  const bool periodic = S > 0 && (s.flags[0] & kStrandPeriodic) != 0;
  auto ownWidths = [&](float* out) {
    strandWidths(s.t.data() + at, points, periodic, assembled.rootWidth, assembled.taper, out + at);
  };
  auto own = [&]() -> const float* {
    if (s.width.size() == SP) return s.width.data() + at;  // a set that kept them
    const bool held = scratch.widthSpan == i && scratch.widthFirst <= first &&
                      first + count <= scratch.widthFirst + scratch.widthCount;
    if (!held) {
      atLeast(scratch.ownWidth, SP);
      ownWidths(scratch.ownWidth.data());
      scratch.widthSpan = i, scratch.widthFirst = first, scratch.widthCount = count;
    }
    return scratch.ownWidth.data() + at;
  };
  try {
    if (!assembled.on) return PointSpan{s.positions.data() + at * 3, s.t.data() + at, width ? own() : nullptr, points};
    const bool times = assembled.lengthChange;
    auto span = [&] {
      return PointSpan{scratch.positions.data() + at * 3, times ? scratch.t.data() + at : s.t.data() + at,
                       times ? scratch.width.data() + at : width ? own() : nullptr, points};
    };
    // What the scratch holds serves a read within its window; a description's read needs the whole set.
    const bool holds = scratch.span == i && scratch.first <= first && first + count <= scratch.first + scratch.count;
    if (holds && (explicitOnly ? scratch.first == 0 && scratch.count == S : !scratch.explicitOnly)) return span();
    const auto t0 = std::chrono::steady_clock::now();
    scratch.span = SIZE_MAX;  // until it holds set i
    atLeast(scratch.positions, SP * 3);
    if (times) atLeast(scratch.t, SP), atLeast(scratch.width, SP);
    atLeast(scratch.flags, S);
    atLeast(scratch.clump, S);
    TubeState& t = *src.tube;
    StrandOutput out;
    out.positions = scratch.positions.data();
    // Without strays that change length the style writes no t or width (style.h): the set's own stand. With them,
    // the strays' are written over the set's own (a set without widths copies none: they are made here first).
    out.t = times ? scratch.t.data() : const_cast<float*>(s.t.data());
    if (times && s.width.size() != SP) ownWidths(scratch.width.data());
    // Without a length change the style neither reads nor writes a width; it is handed the own-width scratch, sized
    // but not made (the widths are made only for a read that wants them).
    if (!times) atLeast(scratch.ownWidth, SP), scratch.widthSpan = SIZE_MAX;
    out.width = times ? scratch.width.data() : scratch.ownWidth.data();
    out.flags = scratch.flags.data();
    out.clump = scratch.clump.data();
    out.copyTimes = times;  // the scratch held another set's
    out.explicitOnly = explicitOnly;
    out.first = first;
    out.count = count;
    out.keep = src.k < t.styleMemos.size() ? &t.styleMemos[src.k] : nullptr;
    out.set = t.strandsGeneration;
    styleStrandsInto(s, assembled.style, assembled.seed, styleStream(t.tube.id, src.k), assembled.rootWidth,
                     assembled.taper, out);
    scratch.span = i;
    scratch.explicitOnly = explicitOnly;
    scratch.first = first, scratch.count = count;
    const PointSpan styled = span();
    if (!explicitOnly && whole && !spanBoxKnown[i]) {  // while the points are in cache
      spanBoxes[i] = hairtubes::positionsBox(styled.positions, styled.points);
      spanBoxKnown[i] = 1;
    }
    t.ms.style += msSince(t0);
    return styled;
  } catch (const std::bad_alloc&) {  // no room for one set's points: nothing to read (the caller says so)
    scratch.span = SIZE_MAX;
    scratch.widthSpan = SIZE_MAX;
    return PointSpan{};
  }
}

void Pipeline::Impl::assemblePoints() {
  size_t points = 0;
  for (const SpanSource& src : spanSources) points += setPoints(*src.set);
  buffers.positions.resize(points * 3);
  buffers.t.resize(points);
  buffers.width.resize(points);
  size_t at = 0;
  for (size_t i = 0; i < spanSources.size(); ++i) {
    const PointSpan s = resolveSpan(i, false, true);
    if (s.points != setPoints(*spanSources[i].set)) {
      // A styled set found no memory for its scratch: no points rather than some points wrong.
      buffers.positions.clear(), buffers.t.clear(), buffers.width.clear();
      pointsAssembled = true;
      return;
    }
    if (s.points > 0) {
      std::memcpy(buffers.positions.data() + at * 3, s.positions, s.points * 3 * sizeof(float));
      std::memcpy(buffers.t.data() + at, s.t, s.points * sizeof(float));
      std::memcpy(buffers.width.data() + at, s.width, s.points * sizeof(float));
    }
    at += s.points;
  }
  pointsAssembled = true;
}

void Pipeline::Impl::assembleAttributes() {
  size_t strands = 0;
  for (const SpanSource& src : spanSources) strands += size_t(std::max(0, src.set->strands));
  StrandBuffers& b = buffers;
  b.r.resize(strands);
  b.theta.resize(strands);
  b.rootUV.resize(strands * 2);
  b.color.resize(strands * 3);
  size_t at = 0;
  for (const SpanSource& src : spanSources) {
    const StrandSet& s = *src.set;
    const size_t S = size_t(std::max(0, s.strands));
    copyInto(b.r, at, s.r, S);
    copyInto(b.theta, at, s.theta, S);
    copyInto(b.rootUV, 2 * at, s.rootUV, 2 * S);
    copyInto(b.color, 3 * at, s.color, 3 * S);
    at += S;
  }
  attributesAssembled = true;
}

void Pipeline::Impl::dropPoints() {
  spanSources.clear();
  spanBoxes.clear();
  spanBoxKnown.clear();
  scratch = StyledScratch{};
  assembled = AssembledStyle{};
  buffers = StrandBuffers{};
  pointsAssembled = false;
  attributesAssembled = false;
  spanLayout.clear();
  positionsDeferred = false;
  for (auto* g : {&positionsGroup, &timesGroup, &perStrandGroup}) g->invalidate();
}

void Pipeline::Impl::buildStaleDebug() {
  if (!debugStale) return;
  try {
    rebuildDynamicDebug();
  } catch (const std::bad_alloc&) {  // read from a const accessor: empty layers rather than a throw
    DebugLayers& d = debug;
    for (std::vector<float>* v : {&d.field, &d.isolinePoints, &d.ringPoints, &d.geodesic, &d.medialPoints,
                                  &d.cellPoints, &d.subTubeRingPoints, &d.segment})
      std::vector<float>().swap(*v);
    for (std::vector<uint32_t>* v : {&d.isolineOffsets, &d.isolineFlags, &d.ringOffsets, &d.ringFlags,
                                     &d.medialOffsets, &d.cellOffsets, &d.cellTube, &d.subTubeRingOffsets,
                                     &d.subTubeInfo})
      std::vector<uint32_t>().swap(*v);
    debugStale = false;
  }
}

std::vector<TubeExpansion> Pipeline::describeExpansion(int tubeId) const {
  Impl& m = *impl_;  // a styled set's points are styled into the scratch when read
  std::vector<TubeExpansion> out;
  for (const Impl::TubeState& t : m.tubes) {
    if (!t.groomed || t.tube.id != tubeId) continue;
    const std::vector<const StrandSet*> sets = t.strandSets();
    if (t.spanAt + sets.size() > m.spanSources.size()) break;  // not assembled (a run failed since)
    // The style pass's strays and clump groups, when made from these strands (describeStyle checks the rest of
    // their keys against the params described).
    const bool memos = t.styleMemos.size() == sets.size();
    for (size_t k = 0; k < sets.size(); ++k) {
      const StrandSet& s = *sets[k];
      out.emplace_back();
      const PointSpan span = m.resolveSpan(t.spanAt + k, true, true);  // the explicit strands' points
      hairtubes::describeExpansion(s, m.assembled.style, m.assembled.seed, styleStream(t.tube.id, k),
                                   m.assembled.rootWidth, m.assembled.taper, span.positions, span.t, span.width,
                                   out.back(),
                                   memos && t.styleMemos[k].set == t.strandsGeneration ? &t.styleMemos[k] : nullptr);
    }
    break;
  }
  return out;
}

void Pipeline::expansionWords(int tubeId, std::vector<uint32_t>& out) const {
  Impl& m = *impl_;  // the sets' memos are kept here (they change no result)
  out.clear();
  for (Impl::TubeState& t : m.tubes) {
    if (!t.groomed || t.tube.id != tubeId) continue;
    const std::vector<const StrandSet*> sets = t.strandSets();
    if (sets.empty()) break;  // no description, as describeExpansion gives none
    if (t.spanAt + sets.size() > m.spanSources.size()) break;  // not assembled (a run failed since)
    const bool memos = t.styleMemos.size() == sets.size();
    t.expansionMemos.resize(sets.size());
    out.push_back(uint32_t(sets.size()));
    for (size_t k = 0; k < sets.size(); ++k) {
      const StrandSet& s = *sets[k];
      const size_t at = out.size();
      out.push_back(0u);
      const PointSpan span = m.resolveSpan(t.spanAt + k, true, true);  // the explicit strands' points
      describeExpansionWords(s, m.assembled.style, m.assembled.seed, styleStream(t.tube.id, k), m.assembled.rootWidth,
                             m.assembled.taper, span.positions, span.t, span.width, out,
                             memos && t.styleMemos[k].set == t.strandsGeneration ? &t.styleMemos[k] : nullptr,
                             &t.expansionMemos[k], t.strandsGeneration);
      out[at] = uint32_t(out.size() - at - 1);
    }
    break;
  }
}

size_t Pipeline::tubeCount() const { return impl_->tubes.size(); }

std::vector<Status> Pipeline::tubeStatuses() const {
  std::vector<Status> out;
  for (const auto& t : impl_->tubes) out.push_back(t.status);
  return out;
}

const StrandBuffers& Pipeline::buffers() const {
  if (!impl_->pointsAssembled) impl_->assemblePoints();  // the concatenation, for callers that want one array
  return strandArrays();
}
size_t Pipeline::pointSpanCount() const { return impl_->spanSources.size(); }

size_t Pipeline::pointSpanPoints(size_t i) const {
  if (i >= impl_->spanSources.size()) return 0;
  return setPoints(*impl_->spanSources[i].set);
}

PointSpan Pipeline::pointSpan(size_t i, bool width) const {
  if (i >= impl_->spanSources.size()) return PointSpan{};
  return impl_->resolveSpan(i, false, width);
}

PointSpan Pipeline::pointSpan(size_t i, size_t first, size_t count, bool width) const {
  if (i >= impl_->spanSources.size()) return PointSpan{};
  return impl_->resolveSpan(i, false, width, first, count);
}

std::array<float, 6> Pipeline::positionsBox() const {
  Impl& m = *impl_;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::array<float, 6> box = {kInf, kInf, kInf, -kInf, -kInf, -kInf};
  for (size_t i = 0; i < m.spanSources.size(); ++i) {
    if (!m.spanBoxKnown[i]) {
      const PointSpan s = m.resolveSpan(i, false, false);  // styled: knows its box now
      if (!m.spanBoxKnown[i]) m.spanBoxes[i] = hairtubes::positionsBox(s.positions, s.points), m.spanBoxKnown[i] = 1;
    }
    const std::array<float, 6>& b = m.spanBoxes[i];
    for (int c = 0; c < 3; ++c) {  // as one box of the concatenation: its min and max are these'
      box[size_t(c)] = b[size_t(c)] < box[size_t(c)] ? b[size_t(c)] : box[size_t(c)];
      box[size_t(c) + 3] = b[size_t(c) + 3] > box[size_t(c) + 3] ? b[size_t(c) + 3] : box[size_t(c) + 3];
    }
  }
  return box;
}
const StrandBuffers& Pipeline::strandArrays() const {
  Impl& m = *impl_;
  // The sets' r, θ, root UV and colour, concatenated, when the per-strand group describes these sets.
  if (!m.attributesAssembled && m.perStrandGroup.holds(m.spanLayout)) m.assembleAttributes();
  return m.buffers;
}
const StrandBuffers& Pipeline::strandLabels() const { return impl_->buffers; }
StrandSpan Pipeline::strandSpan(size_t i) const {
  if (i >= impl_->spanSources.size()) return StrandSpan{};
  const StrandSet& s = *impl_->spanSources[i].set;
  const size_t S = size_t(std::max(0, s.strands));
  if (s.r.size() < S || s.theta.size() < S || s.rootUV.size() < 2 * S || s.color.size() < 3 * S) return StrandSpan{};
  return StrandSpan{s.r.data(), s.theta.data(), s.rootUV.data(), s.color.data(), S};
}

uint32_t Pipeline::bufferVersion(std::string_view name) const {
  const Impl& m = *impl_;
  if (name == "positions" || name == "flags" || name == "clump") return m.positionsGroup.version;
  if (name == "t" || name == "width") return m.timesGroup.version;
  for (const char* perStrand : {"offsets", "tube", "r", "theta", "rootUV", "color"})
    if (name == perStrand) return m.perStrandGroup.version;
  return 0;
}
const DebugLayers& Pipeline::debug() const {
  Impl& m = *impl_;
  if (!m.meshLayersBuilt) {
    try {
      m.buildMeshLayers();
    } catch (const std::bad_alloc&) {  // read from a const accessor: empty layers rather than a throw
      for (std::vector<uint32_t>* v : {&m.debug.meshTriangles, &m.debug.meshEdges}) std::vector<uint32_t>().swap(*v);
      std::vector<float>().swap(m.debug.meshPositions);
    }
    m.meshLayersBuilt = true;
  }
  return groomDebug();
}
const DebugLayers& Pipeline::groomDebug() const {
  impl_->buildStaleDebug();  // the last run's layers, built on first read
  return impl_->debug;
}
StageCounters Pipeline::counters() const { return impl_->counters; }

}  // namespace hairtubes
