// The groom session (pipeline.h). Each tube carries its own chain of cached stages; a stage is recomputed only
// when the key of its inputs changes, so restyling (hairs, ramp, seed) never touches the eigen solve.
//
//   stage       key
//   operators   geometry hash, λ
//   field       geometry hash, λ, field mode, nev       (kept across mesh reloads: a lookaside cache)
//   rings       field key, root orientation, ring params
//   strands     rings key, strand params, the tube's fracture params (fracture.h)
//   style       strand params' seed, root width and taper, style params — applied while the buffers are
//               assembled (written straight into them: no second copy of the strands is kept)
#include "hairtubes/pipeline.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "hairtubes/geodesic.h"
#include "hairtubes/io.h"

namespace hairtubes {

using nlohmann::json;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

uint64_t geometryHash(const PolyMesh& m) {
  uint64_t h = fnv1a64(m.positions.data(), m.positions.size() * sizeof(Vec3));
  h = fnv1a64(m.faceStart.data(), m.faceStart.size() * sizeof(uint32_t), h);
  return fnv1a64(m.faceVerts.data(), m.faceVerts.size() * sizeof(uint32_t), h);
}

// Stage cache keys, from the parameter table (params.h): a stage's key holds the values of its parameters.
std::string operatorsKey(uint64_t geometry, const GroomParams& p) {
  return std::to_string(geometry) + stageKey(p, ParamStage::Operators);
}

std::string fieldKey(uint64_t geometry, const GroomParams& p) {
  return operatorsKey(geometry, p) + stageKey(p, ParamStage::Field);
}

std::string ringsKey(const GroomParams& p) { return stageKey(p, ParamStage::Rings); }

std::string strandsKey(const GroomParams& p) { return stageKey(p, ParamStage::Strands); }

// Only what changes this tube's sub-tubes: its own cell count stands in for `cells` and `tubeCells`, so
// another tube's cell override leaves it alone.
std::string fractureKey(const GroomParams& p, int tubeId) {
  if (!p.fracture.enabled || cellCountFor(p.fracture, tubeId) <= 1) return "off";
  GroomParams mine;
  mine.fracture = p.fracture;
  mine.fracture.cells = cellCountFor(p.fracture, tubeId);
  mine.fracture.tubeCells.clear();
  return stageKey(mine, ParamStage::Fracture);
}

// Style reads strands-stage inputs too (seed, width, taper), but a change of those rebuilds the strands, which
// clears the style key.
std::string styleKey(const GroomParams& p) { return p.style.active() ? stageKey(p, ParamStage::Style) : "off"; }

template <class T>
void append(std::vector<T>& dst, const std::vector<T>& src) {
  dst.insert(dst.end(), src.begin(), src.end());
}

void appendPoints(std::vector<float>& dst, const std::vector<Vec3>& pts) {
  for (const Vec3& p : pts) {
    dst.push_back(float(p.x()));
    dst.push_back(float(p.y()));
    dst.push_back(float(p.z()));
  }
}

// The fracture pattern for the viewer: every cell's image on the cross-section that defines it (§10).
std::vector<std::vector<Vec3>> cellOutlinesOnSection(const RingSet& rings, const FractureParams& f, int tubeId) {
  std::vector<std::vector<Vec3>> out;
  if (rings.rings.empty()) return out;
  const CellPattern pattern = makeCellPattern(rings, f, tubeId);
  const int last = int(rings.rings.size()) - 1;
  int k = int(std::floor(f.section * last + 0.5));
  k = std::max(0, std::min(last, k));
  // A pole (closed end) has no area to draw on: the nearest ring that is not one.
  for (int d = 1; rings.rings[size_t(k)].pole && d <= last; ++d) {
    if (k + d <= last && !rings.rings[size_t(k + d)].pole) k += d;
    else if (k - d >= 0 && !rings.rings[size_t(k - d)].pole) k -= d;
  }
  for (const auto& cell : pattern.cells) {
    if (cell.size() < 3) continue;
    out.push_back(mapPolygonToRing(cell, rings.rings[size_t(k)], pattern.n));
  }
  return out;
}

// Field results survive mesh reloads (re-dropping a file, editing one tube): keyed by geometry + field params.
struct FieldCacheEntry {
  Result<TubeField> field;
  uint64_t lastUse = 0;
};
constexpr size_t kFieldCacheCapacity = 512;

}  // namespace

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
    std::string strandsKey;
    StrandSet strands;                       // unstyled: the style stage writes into the buffers
    std::vector<SubTube> subTubes;           // fracture (empty when off)
    std::vector<std::vector<Vec3>> cellOutlines;  // cells drawn on the pattern's cross-section
    std::string styleKey;
    int strays = 0;                          // strays in the last styled buffers
    std::string geodesicKey;                 // field key + orientation of `geodesic`
    Eigen::VectorXd geodesic;                // per tube vertex (params.geodesic), empty when off or failed
    double geodesicMs = 0;

    Status status;      // outcome of the last run
    TubeField oriented;
    StageTimes ms;
    bool groomed = false;
  };

  GroomParams params;
  bool hasMesh = false;
  CleanMesh clean;
  std::vector<TubeState> tubes;
  std::vector<int32_t> cleanVertexTube, cleanVertexLocal;
  Vec3 groomCenter = Vec3::Zero();
  std::vector<int> active;  // empty = all
  double loadMs = 0, buffersMs = 0, runMs = 0;

  StrandBuffers buffers;
  DebugLayers debug;
  bool buffersStale = true;
  bool debugHasGeodesic = false;  // params.geodesic when the debug layers were last built
  StageCounters counters;

  std::map<std::string, FieldCacheEntry> fieldCache;
  uint64_t useClock = 0;

  bool isActive(int id) const {
    return active.empty() || std::binary_search(active.begin(), active.end(), id);
  }

  Status load(PolyMesh mesh, double parseMs);
  void groomTube(TubeState& t);
  void updateGeodesic(TubeState& t);
  void rebuildBuffers();
  void rebuildStaticDebug();
};

Pipeline::Pipeline() : impl_(std::make_unique<Impl>()) {}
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
  Result<CleanMesh> cleaned = cleanMesh(mesh);
  if (!cleaned.ok()) return cleaned.status;
  clean = std::move(cleaned.value);
  std::vector<Tube> split = splitTubes(clean);
  tubes.clear();
  tubes.resize(split.size());
  cleanVertexTube.assign(clean.mesh.vertexCount(), -1);
  cleanVertexLocal.assign(clean.mesh.vertexCount(), -1);
  for (size_t i = 0; i < split.size(); ++i) {
    TubeState& t = tubes[i];
    t.tube = std::move(split[i]);
    t.topo = analyzeTopology(t.tube.mesh);
    t.report = validateTube(t.tube, t.topo);
    t.geometry = geometryHash(t.tube.mesh);
    for (size_t v = 0; v < t.tube.cleanVertex.size(); ++v) {
      cleanVertexTube[t.tube.cleanVertex[v]] = t.tube.id;
      cleanVertexLocal[t.tube.cleanVertex[v]] = int32_t(v);
    }
  }
  // Root ties are broken toward the groom's bounding-box centre (field.h): independent of tube order and of
  // how tubes are shared among workers, so every worker of a pool and the CLI choose the same roots.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t v = 0; v < clean.mesh.vertexCount(); ++v) {
    if (clean.nonFinite[v]) continue;
    lo = lo.cwiseMin(clean.mesh.positions[v]);
    hi = hi.cwiseMax(clean.mesh.positions[v]);
  }
  groomCenter = (lo + hi).allFinite() ? Vec3(0.5 * (lo + hi)) : Vec3::Zero();
  hasMesh = true;
  active.clear();
  buffersStale = true;
  counters.loads++;
  loadMs = parseMs + msSince(t0);
  rebuildStaticDebug();
  return Status::success();
}

Status Pipeline::setParams(const GroomParams& params) {
  Status valid = validateParams(params);
  if (valid.ok()) impl_->params = params;
  return valid;
}

const GroomParams& Pipeline::params() const { return impl_->params; }

void Pipeline::setActiveTubes(std::vector<int> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids != impl_->active) impl_->buffersStale = true;
  impl_->active = std::move(ids);
}

void Pipeline::Impl::groomTube(TubeState& t) {
  using clock = std::chrono::steady_clock;
  const int id = t.tube.id;
  t.groomed = false;
  if (t.tube.hasNonFinite) {
    t.status = Status::error(StatusCode::NonFinite,
                             "tube " + std::to_string(id) + ": non-finite (NaN or infinite) vertex coordinates", id);
    return;
  }
  t.ms = StageTimes{};

  // (L, M): only needed when the field must be computed.
  const std::string fk = fieldKey(t.geometry, params);
  if (fk != t.fieldKey) {
    auto cached = fieldCache.find(fk);
    if (cached != fieldCache.end()) {
      t.rawField = cached->second.field;
      cached->second.lastUse = ++useClock;
    } else {
      const std::string ok = operatorsKey(t.geometry, params);
      if (ok != t.operatorsKey) {
        const auto t0 = clock::now();
        t.ops = buildOperators(t.tube.mesh, params.field.lambda);
        t.operatorsKey = ok;
        counters.operators++;
        t.ms.operators = msSince(t0);
      }
      const auto t0 = clock::now();
      t.rawField = computeField(t.tube, t.topo, t.ops, params.field);
      t.ms.field = msSince(t0);
      counters.fields++;
      if (!t.rawField.value.eigenvalues.empty()) counters.eigenSolves++;
      if (fieldCache.size() >= kFieldCacheCapacity) {
        auto oldest = std::min_element(fieldCache.begin(), fieldCache.end(), [](const auto& a, const auto& b) {
          return a.second.lastUse < b.second.lastUse;
        });
        fieldCache.erase(oldest);
      }
      fieldCache[fk] = FieldCacheEntry{t.rawField, ++useClock};
    }
    t.fieldKey = fk;
    t.ringsKey.clear();
  }
  if (!t.rawField.ok()) {
    t.status = t.rawField.status;
    return;
  }

  const bool flip = params.flipAll != (params.flipTubes.count(id) > 0);
  TubeField oriented = orientField(t.rawField.value, groomCenter, flip);
  const std::string rk = ringsKey(params) + (oriented.flipped ? "F" : "-");
  if (rk != t.ringsKey) {
    const auto t0 = clock::now();
    t.rings = buildRings(t.tube.mesh, oriented, params.rings);
    t.ms.rings = msSince(t0);
    counters.rings++;
    t.ringsKey = rk;
    t.strandsKey.clear();
  }
  t.oriented = std::move(oriented);
  if (!t.rings.ok()) {
    t.status = t.rings.status;
    if (t.status.tube < 0) t.status.tube = id;
    return;
  }

  const std::string sk = strandsKey(params) + fractureKey(params, id);
  if (sk != t.strandsKey) {
    const auto t0 = clock::now();
    t.subTubes.clear();
    t.cellOutlines.clear();
    if (fractureKey(params, id) == "off") {
      buildStrandsInto(t.strands, t.tube.mesh, t.rings.value, params.strands, id);
    } else {
      buildFracturedStrandsInto(t.strands, t.tube.mesh, t.rings.value, params.strands, params.fracture, id,
                                &t.subTubes);
      t.cellOutlines = cellOutlinesOnSection(t.rings.value, params.fracture, id);
    }
    t.ms.strands = msSince(t0);
    counters.strands++;
    buffersStale = true;
    if (t.strands.strands == 0) {  // buildStrands returns no strands only when it could not allocate them
      t.strandsKey.clear();
      t.status = Status::error(StatusCode::Internal,
                               "tube " + std::to_string(id) + ": out of memory building " +
                                   std::to_string(params.strands.hairsPerTube) + " strands; lower hairs per tube",
                               id);
      return;
    }
    t.strandsKey = sk;
    t.styleKey.clear();
  }
  const std::string stk = styleKey(params);
  if (stk != t.styleKey) buffersStale = true;  // styled while the buffers are assembled
  if (params.geodesic) updateGeodesic(t);
  t.status = Status::success();
  t.groomed = true;
}

void Pipeline::Impl::updateGeodesic(TubeState& t) {
  const std::string key = t.fieldKey + (t.oriented.flipped ? "F" : "-");
  if (key == t.geodesicKey) return;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string ok = operatorsKey(t.geometry, params);
  if (ok != t.operatorsKey) {  // a field from the lookaside cache skipped the operators
    t.ops = buildOperators(t.tube.mesh, params.field.lambda);
    t.operatorsKey = ok;
    counters.operators++;
  }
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
  for (Impl::TubeState& t : m.tubes) {
    if (!m.isActive(t.tube.id)) {
      if (t.groomed) m.buffersStale = true;
      t.groomed = false;
      continue;
    }
    const bool was = t.groomed;
    try {
      m.groomTube(t);
    } catch (const std::bad_alloc&) {
      t.status = Status::error(StatusCode::Internal, "tube " + std::to_string(t.tube.id) + ": out of memory", t.tube.id);
      t.groomed = false;
    } catch (const std::exception& e) {
      t.status = Status::error(StatusCode::Internal, "tube " + std::to_string(t.tube.id) + ": " + e.what(), t.tube.id);
      t.groomed = false;
    }
    if (was != t.groomed) m.buffersStale = true;
  }
  if (m.params.geodesic != m.debugHasGeodesic) m.buffersStale = true;
  if (m.buffersStale) {
    const auto tb = std::chrono::steady_clock::now();
    try {
      m.rebuildBuffers();
    } catch (const std::bad_alloc&) {
      m.buffers = StrandBuffers{};
      m.buffersStale = true;
      return Status::error(StatusCode::Internal,
                           "out of memory assembling the strand buffers; lower hairs per tube or points per ring");
    }
    m.buffersMs = msSince(tb);
    m.counters.buffers++;
    m.buffersStale = false;
  } else {
    m.buffersMs = 0;
  }
  m.runMs = msSince(t0);
  return Status::success();
}

void Pipeline::Impl::rebuildStaticDebug() {
  DebugLayers& d = debug;
  d = DebugLayers{};
  const PolyMesh& mesh = clean.mesh;
  d.meshPositions.reserve(mesh.vertexCount() * 3);
  for (const Vec3& p : mesh.positions) {
    d.meshPositions.push_back(float(p.x()));
    d.meshPositions.push_back(float(p.y()));
    d.meshPositions.push_back(float(p.z()));
  }
  // Display triangulation: a fan from corner 0 (the viewer's shading only; the core uses polygons).
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    for (size_t i = 1; i + 1 < n; ++i) {
      d.meshTriangles.push_back(v[0]);
      d.meshTriangles.push_back(v[i]);
      d.meshTriangles.push_back(v[i + 1]);
    }
    for (size_t i = 0; i < n; ++i) {
      uint32_t a = v[i], b = v[(i + 1) % n];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  for (const auto& e : edges) {
    d.meshEdges.push_back(e.first);
    d.meshEdges.push_back(e.second);
  }
  d.vertexTube.assign(cleanVertexTube.begin(), cleanVertexTube.end());
}

void Pipeline::Impl::rebuildBuffers() {
  // clear() + resize, not a fresh object: the vectors keep their capacity, so a restyle does not page-fault
  // ~200 MB anew.
  StrandBuffers& b = buffers;
  for (auto* v : {&b.positions, &b.r, &b.theta, &b.rootUV, &b.color, &b.t, &b.width}) v->clear();
  for (auto* v : {&b.offsets, &b.tube, &b.flags, &b.clump}) v->clear();
  size_t strands = 0, points = 0;
  for (const TubeState& t : tubes) {
    if (!t.groomed) continue;
    strands += size_t(t.strands.strands);
    points += size_t(t.strands.strands) * size_t(t.strands.pointsPerStrand);
  }
  // The styled arrays are written in place by the style stage; the rest are appended as built.
  b.positions.resize(points * 3);
  b.t.resize(points);
  b.width.resize(points);
  b.flags.resize(strands);
  b.clump.resize(strands);
  b.offsets.reserve(strands + 1);
  b.offsets.push_back(0);
  size_t strandAt = 0, pointAt = 0;
  const std::string stk = styleKey(params);
  for (TubeState& t : tubes) {
    if (!t.groomed) continue;
    const StrandSet& s = t.strands;
    const auto t0 = std::chrono::steady_clock::now();
    StrandOutput out;
    out.positions = b.positions.data() + pointAt * 3;
    out.t = b.t.data() + pointAt;
    out.width = b.width.data() + pointAt;
    out.flags = b.flags.data() + strandAt;
    out.clump = b.clump.data() + strandAt;
    styleStrandsInto(s, params.style, params.strands.seed, t.tube.id, params.strands.rootWidth, params.strands.taper,
                     out);
    t.styleKey = stk;
    t.strays = 0;
    for (int i = 0; i < s.strands; ++i) t.strays += (out.flags[i] & kStrandStray) ? 1 : 0;
    t.ms.style = msSince(t0);
    counters.styles++;
    append(b.r, s.r);
    append(b.theta, s.theta);
    append(b.rootUV, s.rootUV);
    append(b.color, s.color);
    for (int i = 0; i < s.strands; ++i) {
      b.offsets.push_back(b.offsets.back() + uint32_t(s.pointsPerStrand));
      b.tube.push_back(uint32_t(t.tube.id));
    }
    strandAt += size_t(s.strands);
    pointAt += size_t(s.strands) * size_t(s.pointsPerStrand);
  }

  // Dynamic debug layers: field values, traced isolines, rings, medial axes.
  DebugLayers& d = debug;
  d.field.assign(clean.mesh.vertexCount(), std::numeric_limits<float>::quiet_NaN());
  d.isolinePoints.clear();
  d.isolineOffsets.assign(1, 0);
  d.isolineFlags.clear();
  d.ringPoints.clear();
  d.ringOffsets.assign(1, 0);
  d.ringFlags.clear();
  debugHasGeodesic = params.geodesic;
  d.geodesic.assign(params.geodesic ? clean.mesh.vertexCount() : 0, std::numeric_limits<float>::quiet_NaN());
  d.medialPoints.clear();
  d.medialOffsets.assign(1, 0);
  d.cellPoints.clear();
  d.cellOffsets.assign(1, 0);
  d.cellTube.clear();
  d.subTubeRingPoints.clear();
  d.subTubeRingOffsets.assign(1, 0);
  d.subTubeInfo.clear();
  for (const TubeState& t : tubes) {
    if (!t.groomed) continue;
    for (size_t v = 0; v < t.tube.cleanVertex.size(); ++v) {
      d.field[t.tube.cleanVertex[v]] = float(t.oriented.values[Eigen::Index(v)]);
    }
    const RingSet& rs = t.rings.value;
    for (size_t i = 0; i < rs.tracedIsolines.size(); ++i) {
      const Isoline& line = rs.tracedIsolines[i];
      appendPoints(d.isolinePoints, line.points);
      if (line.closed && !line.points.empty()) appendPoints(d.isolinePoints, {line.points.front()});
      d.isolineOffsets.push_back(uint32_t(d.isolinePoints.size() / 3));
      const bool kept = i < rs.tracedKept.size() && rs.tracedKept[i];
      d.isolineFlags.push_back((line.closed ? 1u : 0u) | (kept ? 2u : 0u));
    }
    if (params.geodesic && size_t(t.geodesic.size()) == t.tube.cleanVertex.size()) {
      for (size_t v = 0; v < t.tube.cleanVertex.size(); ++v)
        d.geodesic[t.tube.cleanVertex[v]] = float(t.geodesic[Eigen::Index(v)]);
    }
    for (const Ring& ring : t.rings.value.rings) {
      appendPoints(d.ringPoints, ring.points);
      d.ringOffsets.push_back(uint32_t(d.ringPoints.size() / 3));
      d.ringFlags.push_back((ring.interpolated ? 1u : 0u) | (ring.pole ? 2u : 0u) | (ring.flat ? 4u : 0u));
    }
    appendPoints(d.medialPoints, t.rings.value.medialAxis);
    d.medialOffsets.push_back(uint32_t(d.medialPoints.size() / 3));
    for (const std::vector<Vec3>& outline : t.cellOutlines) {
      if (outline.empty()) continue;
      appendPoints(d.cellPoints, outline);
      appendPoints(d.cellPoints, {outline.front()});
      d.cellOffsets.push_back(uint32_t(d.cellPoints.size() / 3));
      d.cellTube.push_back(uint32_t(t.tube.id));
    }
    for (const SubTube& sub : t.subTubes) {
      const uint32_t first = uint32_t(d.subTubeRingOffsets.size() - 1);
      for (const Ring& ring : sub.rings.rings) {
        appendPoints(d.subTubeRingPoints, ring.points);
        d.subTubeRingOffsets.push_back(uint32_t(d.subTubeRingPoints.size() / 3));
      }
      for (uint32_t x : {uint32_t(t.tube.id), uint32_t(sub.cell), first, uint32_t(sub.rings.rings.size())})
        d.subTubeInfo.push_back(x);
    }
  }
}

size_t Pipeline::tubeCount() const { return impl_->tubes.size(); }

std::vector<Status> Pipeline::tubeStatuses() const {
  std::vector<Status> out;
  for (const auto& t : impl_->tubes) out.push_back(t.status);
  return out;
}

const StrandBuffers& Pipeline::buffers() const { return impl_->buffers; }
const DebugLayers& Pipeline::debug() const { return impl_->debug; }
StageCounters Pipeline::counters() const { return impl_->counters; }

std::string countersToJson(const StageCounters& c) {
  return json{{"loads", c.loads}, {"operators", c.operators}, {"eigenSolves", c.eigenSolves}, {"fields", c.fields},
              {"rings", c.rings}, {"strands", c.strands},     {"styles", c.styles},   {"buffers", c.buffers}}
      .dump();
}

uint32_t fnv1a32(const void* data, size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint32_t h = 0x811c9dc5u;
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x01000193u;
  }
  return h;
}

namespace {

std::string checksumString(const std::vector<float>& positions) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a32:%08x", fnv1a32(positions.data(), positions.size() * sizeof(float)));
  return buf;
}


json reportTubeJson(const TubeReport& r) {
  json sizes = json::object();
  for (const auto& [size, count] : r.faceSizes) sizes[std::to_string(size)] = count;
  return {{"id", r.id},
          {"vertices", r.vertices},
          {"faces", r.faces},
          {"faceSizes", sizes},
          {"boundaryLoops", r.boundaryLoopSizes},
          {"nonManifoldEdges", r.nonManifoldEdges},
          {"nonManifoldVertices", r.nonManifoldVertices},
          {"euler", r.euler},
          {"genus", r.genus},
          {"nonFinite", r.nonFinite},
          {"warnings", r.warnings}};
}

// A guess from topology alone, before any field is computed (the report is available without a run).
TubeClass topologyClass(const Tube& tube, const Topology& topo) {
  if (tube.hasNonFinite) return TubeClass::Unknown;
  if (!topo.manifold()) return TubeClass::NonManifold;
  const size_t loops = topo.boundaryLoops.size();
  if (loops > 2) return TubeClass::Branching;
  if (loops == 2) return TubeClass::OpenBoth;
  if (loops == 0) return topo.genus == 1 ? TubeClass::Ring : TubeClass::Closed;
  return TubeClass::Unknown;  // one loop: closed tip or card, decided by the isolines
}

}  // namespace

std::string Pipeline::reportJson() const {
  const Impl& m = *impl_;
  if (!m.hasMesh) return json{{"clean", nullptr}, {"tubes", json::array()}}.dump();
  const CleanReport& c = m.clean.report;
  json out;
  out["clean"] = {{"inputVertices", c.inputVertices},
                  {"inputFaces", c.inputFaces},
                  {"weldedVertices", c.weldedVertices},
                  {"repeatedCornersRemoved", c.repeatedCornersRemoved},
                  {"collapsedFacesDropped", c.collapsedFacesDropped},
                  {"degenerateFacesDropped", c.degenerateFacesDropped},
                  {"unreferencedVerticesDropped", c.unreferencedVerticesDropped},
                  {"nonFiniteVertices", c.nonFiniteVertices}};
  json tubes = json::array();
  for (const auto& t : m.tubes) {
    json r = reportTubeJson(t.report);
    const bool decided = t.rawField.ok() && !t.fieldKey.empty();
    r["class"] = toString(decided ? t.rawField.value.tubeClass : topologyClass(t.tube, t.topo));
    tubes.push_back(r);
  }
  out["tubes"] = tubes;
  return out.dump();
}

std::string Pipeline::statsJson() const {
  const Impl& m = *impl_;
  json tubes = json::array();
  size_t groomed = 0, failed = 0, strands = 0, points = 0;
  StageTimes total;
  for (const auto& t : m.tubes) {
    if (!m.isActive(t.tube.id)) continue;
    json j;
    j["id"] = t.tube.id;
    j["status"] = t.status.ok() ? "ok" : toString(t.status.code);
    if (!t.status.ok()) j["message"] = t.status.message;
    const bool hasField = t.rawField.ok() && !t.fieldKey.empty();
    j["class"] = toString(hasField ? t.rawField.value.tubeClass : topologyClass(t.tube, t.topo));
    j["vertices"] = t.tube.mesh.vertexCount();
    j["faces"] = t.tube.mesh.faceCount();
    j["eigenvalues"] = hasField ? json(t.rawField.value.eigenvalues) : json::array();
    j["field"] = hasField ? json(t.rawField.value.source) : json(nullptr);
    j["chosenEigenvector"] = hasField ? t.rawField.value.chosen : 0;
    j["flipped"] = t.groomed && t.oriented.flipped;
    const int ringCount = t.groomed ? int(t.rings.value.rings.size()) : 0;
    j["rings"] = ringCount;
    j["strands"] = t.groomed ? t.strands.strands : 0;
    j["points"] = t.groomed ? t.strands.strands * t.strands.pointsPerStrand : 0;
    json warnings = t.report.warnings;
    if (t.groomed) {
      for (const std::string& w : t.rings.value.warnings) warnings.push_back(w);
    }
    j["warnings"] = warnings;
    j["strays"] = t.groomed ? t.strays : 0;
    if (m.params.geodesic) j["geodesicMs"] = t.geodesicMs;
    j["subTubes"] = t.groomed ? t.subTubes.size() : 0;
    j["ms"] = {{"operators", t.ms.operators}, {"field", t.ms.field},     {"rings", t.ms.rings},
               {"strands", t.ms.strands},     {"style", t.ms.style}};
    if (t.groomed) {
      const RingDiagnostics& d = t.rings.value.diagnostics;
      j["diagnostics"] = {{"spacingCV", d.spacingCV},
                          {"maxTwistDegrees", d.maxTwistDegrees},
                          {"droppedOpenIsolines", d.droppedOpenIsolines},
                          {"interpolatedRings", d.interpolatedRings}};
      groomed++;
      strands += size_t(t.strands.strands);
      points += size_t(t.strands.strands) * size_t(t.strands.pointsPerStrand);
    } else {
      j["diagnostics"] = nullptr;
      failed++;
    }
    total.operators += t.ms.operators;
    total.field += t.ms.field;
    total.rings += t.ms.rings;
    total.strands += t.ms.strands;
    total.style += t.ms.style;
    tubes.push_back(j);
  }
  json out;
  out["tubes"] = tubes;
  out["totals"] = {{"tubes", tubes.size()},
                   {"groomed", groomed},
                   {"failed", failed},
                   {"strands", strands},
                   {"points", points},
                   {"ms",
                    {{"load", m.loadMs},
                     {"operators", total.operators},
                     {"field", total.field},
                     {"rings", total.rings},
                     {"strands", total.strands},
                     {"style", total.style},
                     {"buffers", m.buffersMs},
                     {"run", m.runMs}}}};
  out["checksum"] = checksumString(m.buffers.positions);
  out["counters"] = json::parse(countersToJson(m.counters));
  return out.dump();
}

std::string Pipeline::fieldJson() const {
  const Impl& m = *impl_;
  json tubes = json::array();
  // File vertex order: several file vertices may weld into one clean vertex; each is listed.
  std::vector<json> vertices(m.tubes.size(), json::array()), values(m.tubes.size(), json::array());
  for (size_t fv = 0; fv < m.clean.fileToClean.size(); ++fv) {
    const int32_t c = m.clean.fileToClean[fv];
    if (c < 0) continue;
    const int32_t tube = m.cleanVertexTube[size_t(c)];
    if (tube < 0) continue;
    const auto& t = m.tubes[size_t(tube)];
    if (!t.groomed) continue;
    vertices[size_t(tube)].push_back(fv);
    values[size_t(tube)].push_back(t.oriented.values[m.cleanVertexLocal[size_t(c)]]);
  }
  for (size_t i = 0; i < m.tubes.size(); ++i) {
    const auto& t = m.tubes[i];
    if (!m.isActive(t.tube.id)) continue;
    json j;
    j["id"] = t.tube.id;
    j["status"] = t.status.ok() ? "ok" : toString(t.status.code);
    if (t.groomed) {
      j["source"] = t.oriented.source;
      j["eigenvalues"] = t.oriented.eigenvalues;
      j["flipped"] = t.oriented.flipped;
    }
    j["vertices"] = std::move(vertices[i]);
    j["values"] = std::move(values[i]);
    tubes.push_back(j);
  }
  return json{{"tubes", tubes}}.dump();
}

std::string Pipeline::matrixMarket(bool mass) const {
  const Impl& m = *impl_;
  if (!m.hasMesh) return {};
  // Over the whole clean mesh (tubes are disjoint, so this is the block-diagonal of the per-tube operators).
  PolyMesh finite = m.clean.mesh;
  Operators ops = buildOperators(finite, m.params.field.lambda);
  std::ostringstream out;
  out.precision(17);
  const Eigen::Index n = ops.L.rows();
  out << "%%MatrixMarket matrix coordinate real symmetric\n";
  out << "% hairtubes " << (mass ? "lumped mass M" : "Laplacian L (PSD)") << ", lambda = " << ops.lambda << "\n";
  if (mass) {
    out << n << " " << n << " " << n << "\n";
    for (Eigen::Index i = 0; i < n; ++i) out << i + 1 << " " << i + 1 << " " << ops.mass[i] << "\n";
    return out.str();
  }
  size_t nnz = 0;
  for (Eigen::Index c = 0; c < ops.L.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(ops.L, c); it; ++it) nnz += it.row() >= it.col();
  }
  out << n << " " << n << " " << nnz << "\n";
  for (Eigen::Index c = 0; c < ops.L.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(ops.L, c); it; ++it) {
      if (it.row() >= it.col()) out << it.row() + 1 << " " << it.col() + 1 << " " << it.value() << "\n";
    }
  }
  return out.str();
}

std::string Pipeline::fileVertexMapJson() const {
  return json{{"fileToRow", impl_->clean.fileToClean}}.dump();
}

}  // namespace hairtubes
