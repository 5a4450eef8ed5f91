// One job: the session's JSON records (schemas in the README) — the validation report, the per-tube stats with
// the positions checksum (the CLI's --stats), the field values, the stage counters. Read-only over the state.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <limits>

#include "pipeline_state.h"

#ifdef __wasm_simd128__
#include <wasm_simd128.h>
#endif

namespace hairtubes {

using nlohmann::json;

std::string countersToJson(const StageCounters& c) {
  return json{{"loads", c.loads}, {"operators", c.operators}, {"eigenSolves", c.eigenSolves}, {"fields", c.fields},
              {"rings", c.rings}, {"strands", c.strands},     {"styles", c.styles},   {"buffers", c.buffers}}
      .dump();
}

namespace {
// FNV-1a continued from `h`: the hash of a concatenation is its parts' hashes chained.
uint32_t fnv1a32From(uint32_t h, const void* data, size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x01000193u;
  }
  return h;
}
}  // namespace

uint32_t fnv1a32(const void* data, size_t bytes) { return fnv1a32From(0x811c9dc5u, data, bytes); }

namespace {
// Grows lo/hi by n points x, y, z, one after another. Selects, not std::min: a NaN x fails x < lo and keeps lo, as
// the JS pass does.
void growBoxInOrder(const float* xyz, size_t n, float (&lo)[3], float (&hi)[3]) {
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = xyz[3 * i + size_t(c)];
      lo[c] = v < lo[c] ? v : lo[c];
      hi[c] = v > hi[c] ? v : hi[c];
    }
}

// The same box, four points at a time on 12 lanes (lane j holds axis j mod 3), so the selects vectorise (a pass
// over the sample's points took 46 ms natively one coordinate at a time). Two floats that compare equal are the
// same float unless they are zeros of two signs, and a NaN is never chosen; so the lanes give the box the points in
// order give, except maybe the sign of a zero bound, found apart below.
void growBox(const float* xyz, size_t n, float (&lo)[3], float (&hi)[3]) {
  constexpr size_t kLanes = 12;
  const size_t blocks = n / 4;
  if (blocks < 2) return growBoxInOrder(xyz, n, lo, hi);
  float l[kLanes], h[kLanes];
  for (size_t j = 0; j < kLanes; ++j) l[j] = lo[j % 3], h[j] = hi[j % 3];
#ifdef __wasm_simd128__
  // LLVM keeps the selects scalar here (29 ms for the benchmark groom's points); pmin(l, v) is v < l ? v : l and
  // pmax(h, v) is h < v ? v : h, lane by lane, NaN included.
  v128_t vl[3], vh[3];
  for (int q = 0; q < 3; ++q) vl[q] = wasm_v128_load(l + 4 * q), vh[q] = wasm_v128_load(h + 4 * q);
  for (size_t b = 0; b < blocks; ++b)
    for (int q = 0; q < 3; ++q) {
      const v128_t v = wasm_v128_load(xyz + b * kLanes + size_t(4 * q));
      vl[q] = wasm_f32x4_pmin(vl[q], v);
      vh[q] = wasm_f32x4_pmax(vh[q], v);
    }
  for (int q = 0; q < 3; ++q) wasm_v128_store(l + 4 * q, vl[q]), wasm_v128_store(h + 4 * q, vh[q]);
#else
  for (size_t b = 0; b < blocks; ++b) {
    const float* v = xyz + b * kLanes;
    for (size_t j = 0; j < kLanes; ++j) {
      l[j] = v[j] < l[j] ? v[j] : l[j];
      h[j] = v[j] > h[j] ? v[j] : h[j];
    }
  }
#endif
  float blo[3] = {l[0], l[1], l[2]}, bhi[3] = {h[0], h[1], h[2]};
  for (size_t j = 3; j < kLanes; ++j) {
    const size_t c = j % 3;
    blo[c] = l[j] < blo[c] ? l[j] : blo[c];
    bhi[c] = h[j] > bhi[c] ? h[j] : bhi[c];
  }
  growBoxInOrder(xyz + blocks * kLanes, n - blocks * 4, blo, bhi);
  // A zero bound takes its sign as the points in order give it: the bound it started from if that was a zero
  // already, else the first zero coordinate of its axis (no later zero compares less, or greater).
  auto firstZero = [&](int c, float start) {
    if (start == 0) return start;
    for (size_t i = 0; i < n; ++i)
      if (xyz[3 * i + size_t(c)] == 0) return xyz[3 * i + size_t(c)];
    return start;  // unreachable: the bound is one of the coordinates
  };
  for (int c = 0; c < 3; ++c) {
    lo[c] = blo[c] == 0 ? firstZero(c, lo[c]) : blo[c];
    hi[c] = bhi[c] == 0 ? firstZero(c, hi[c]) : bhi[c];
  }
}
constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace

std::array<float, 6> positionsBox(const std::vector<float>& xyz) {
  float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  growBox(xyz.data(), xyz.size() / 3, lo, hi);
  return {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
}

std::array<float, 6> positionsBox(const float* xyz, size_t points) {
  float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  if (xyz) growBox(xyz, points, lo, hi);
  return {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
}

namespace {

// The checksum of the spans' positions concatenated, without concatenating them (a styled set is styled as it is
// read, one at a time).
std::string checksumString(const Pipeline& p) {
  uint32_t h = 0x811c9dc5u;
  for (size_t i = 0; i < p.pointSpanCount(); ++i) {
    const PointSpan s = p.pointSpan(i, false);
    if (s.points != p.pointSpanPoints(i)) return std::string();  // a styled set found no memory: not hashed
    h = fnv1a32From(h, s.positions, s.points * 3 * sizeof(float));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a32:%08x", h);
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

json point(const Vec3& p) { return json::array({p.x(), p.y(), p.z()}); }

// A branching tube's segment graph (segments.h): each segment with its strands and tipward end, each junction
// with the segment it continues and its branches (segment -1: the hub, or a root loop right at a fork).
json segmentGraphJson(const SegmentTree& tree, const std::vector<RingSet>& rings, const BranchStrands& branch) {
  json segments = json::array(), junctions = json::array();
  std::vector<int> roots;
  for (const TubeSegment& s : tree.segments) {
    const RingSet& rs = rings[size_t(s.id)];
    segments.push_back({{"id", s.id},
                        {"parent", s.parent},
                        {"children", s.children},
                        {"strands", branch.segmentStrands[size_t(s.id)]},
                        {"rings", rs.rings.size()},
                        {"field", s.field.source},
                        {"length", s.to - s.from},
                        {"faces", s.piece.mesh.faceCount()},
                        {"tip", s.children.empty()},
                        {"end", point(rs.rings.back().centroid)}});
    if (s.parent < 0) roots.push_back(s.id);
    if (!s.children.empty())
      junctions.push_back({{"segment", s.id}, {"branches", s.children}, {"at", point(rs.rings.back().centroid)}});
  }
  if (roots.size() > 1) {  // the root is a region (a hub) that every root segment leaves
    Vec3 c = Vec3::Zero();
    for (int r : roots) c += rings[size_t(r)].rings[0].centroid / double(roots.size());
    junctions.insert(junctions.begin(), json{{"segment", -1}, {"branches", roots}, {"at", point(c)}});
  }
  return {{"root", tree.root}, {"segments", segments}, {"junctions", junctions}};
}

}  // namespace

// world = origin + scale · (positions and widths the core gives), in double (frame.h).
static json frameJson(const GroomFrame& f) {
  return {{"origin", {f.origin.x(), f.origin.y(), f.origin.z()}}, {"scale", f.scale}};
}

std::string Pipeline::reportJson() const {
  const Impl& m = *impl_;
  if (!m.hasMesh) return json{{"clean", nullptr}, {"tubes", json::array()}, {"warnings", json::array()}}.dump();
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
    r["class"] = toString(t.reportedClass());
    tubes.push_back(r);
  }
  out["tubes"] = tubes;
  out["warnings"] = m.clean.mesh.warnings;  // the mesh's own (the reader's): no tube to put them on
  out["frame"] = frameJson(m.frame);
  return out.dump();
}

std::string Pipeline::statsJson() const { return statsRecord(true); }
std::string Pipeline::statsJsonWithoutChecksum() const { return statsRecord(false); }

std::string Pipeline::statsRecord(bool withChecksum) const {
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
    const bool hasField = t.fieldDecided();
    // The field the strands came from: a fallback's when the first field's rings failed.
    const TubeField& field = t.fieldFallback && !t.branching ? t.oriented : t.rawField.value;
    j["class"] = toString(t.reportedClass());
    j["vertices"] = t.tube.mesh.vertexCount();
    j["faces"] = t.tube.mesh.faceCount();
    j["eigenvalues"] = hasField ? json(field.eigenvalues) : json::array();
    j["field"] = hasField ? json(field.source) : json(nullptr);
    j["chosenEigenvector"] = hasField ? field.chosen : 0;
    const bool branched = t.groomed && t.branching;
    const bool flip = m.params.flipAll != (m.params.flipTubes.count(t.tube.id) > 0);
    j["flipped"] = t.groomed && (branched ? flip : t.oriented.flipped);
    int ringCount = 0;
    if (branched) {
      for (const RingSet& rs : t.segmentRings.value) ringCount += int(rs.rings.size());
    } else if (t.groomed) {
      ringCount = int(t.rings.value.rings.size());
    }
    j["rings"] = ringCount;
    j["strands"] = t.groomed ? t.strandCount() : 0;
    j["points"] = t.groomed ? t.pointCount() : 0;
    json warnings = t.report.warnings;
    if (branched) {
      for (const std::string& w : t.tree.value.warnings) warnings.push_back(w);
      for (const RingSet& rs : t.segmentRings.value)
        for (const std::string& w : rs.warnings) warnings.push_back(w);
      j["segments"] = segmentGraphJson(t.tree.value, t.segmentRings.value, t.branch);
    } else if (t.groomed) {
      for (const std::string& w : field.warnings) warnings.push_back(w);
      if (t.fieldFallback) warnings.push_back(t.fallbackNote);
      for (const std::string& w : t.rings.value.warnings) warnings.push_back(w);
    }
    j["warnings"] = warnings;
    j["strays"] = t.groomed ? t.strays : 0;
    if (m.params.geodesic) j["geodesicMs"] = t.geodesicMs;
    j["subTubes"] = t.groomed ? t.subTubes.size() : 0;
    j["ms"] = {{"operators", t.ms.operators}, {"field", t.ms.field},     {"rings", t.ms.rings},
               {"strands", t.ms.strands},     {"style", t.ms.style}};
    if (t.branching) j["ms"]["segments"] = t.ms.segments;
    if (branched) {
      j["diagnostics"] = nullptr;
      groomed++;
      strands += t.strandCount();
      points += t.pointCount();
    } else if (t.groomed) {
      const RingDiagnostics& d = t.rings.value.diagnostics;
      j["diagnostics"] = {{"spacingCV", d.spacingCV},
                          {"maxTwistDegrees", d.maxTwistDegrees},
                          {"droppedOpenIsolines", d.droppedOpenIsolines},
                          {"interpolatedRings", d.interpolatedRings}};
      groomed++;
      strands += t.strandCount();
      points += t.pointCount();
    } else {
      j["diagnostics"] = nullptr;
      failed++;
    }
    total.operators += t.ms.operators;
    total.field += t.ms.field;
    total.rings += t.ms.rings;
    total.strands += t.ms.strands;
    total.style += t.ms.style;
    total.segments += t.ms.segments;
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
                     {"segments", total.segments},
                     {"buffers", m.buffersMs},
                     {"run", m.runMs}}}};
  out["warnings"] = m.hasMesh ? m.clean.mesh.warnings : std::vector<std::string>();  // as in the report
  // Deferred positions (setStyleDeferred) are partly unspecified: no hash of them.
  out["checksum"] = withChecksum && !m.positionsDeferred ? checksumString(*this) : std::string();
  out["frame"] = frameJson(m.frame);
  out["counters"] = json::parse(countersToJson(m.counters));
  return out.dump();
}

std::string Pipeline::fieldJson() const {
  const Impl& m = *impl_;
  json tubes = json::array();
  // File vertex order: several file vertices may weld into one clean vertex; each is listed.
  // Pieces of a split non-manifold tube share clean vertices: each copy is listed (owners of each clean vertex,
  // CSR, in tube order; a piece pinched onto itself lists its two copies).
  std::vector<uint32_t> start(m.clean.mesh.vertexCount() + 1, 0);
  for (const auto& t : m.tubes)
    for (uint32_t c : t.tube.cleanVertex) ++start[c + 1];
  for (size_t c = 0; c + 1 < start.size(); ++c) start[c + 1] += start[c];
  std::vector<std::pair<uint32_t, uint32_t>> owners(start.back());
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < m.tubes.size(); ++i)
    for (size_t v = 0; v < m.tubes[i].tube.cleanVertex.size(); ++v)
      owners[fill[m.tubes[i].tube.cleanVertex[v]]++] = {uint32_t(i), uint32_t(v)};
  // A branching tube has no oriented field: its value is the distance from its root, normalised (the viewer's
  // field layer, debug_layers.cpp). Reading `oriented` there read past an empty vector (found by fuzz_pipeline).
  std::vector<double> rootDistanceScale(m.tubes.size(), 0.0);
  for (size_t i = 0; i < m.tubes.size(); ++i) {
    const Eigen::VectorXd& d = m.tubes[i].tree.value.distance;
    if (m.tubes[i].branching && d.size() > 0 && d.maxCoeff() > 0) rootDistanceScale[i] = 1.0 / d.maxCoeff();
  }
  std::vector<json> vertices(m.tubes.size(), json::array()), values(m.tubes.size(), json::array());
  for (size_t fv = 0; fv < m.clean.fileToClean.size(); ++fv) {
    const int32_t c = m.clean.fileToClean[fv];
    if (c < 0) continue;
    for (uint32_t k = start[size_t(c)]; k < start[size_t(c) + 1]; ++k) {
      const auto [tube, local] = owners[k];
      const auto& t = m.tubes[tube];
      if (!t.groomed) continue;
      const Eigen::VectorXd& field = t.branching ? t.tree.value.distance : t.oriented.values;
      if (Eigen::Index(local) >= field.size()) continue;
      vertices[tube].push_back(fv);
      values[tube].push_back(t.branching ? field[Eigen::Index(local)] * rootDistanceScale[tube]
                                         : field[Eigen::Index(local)]);
    }
  }
  for (size_t i = 0; i < m.tubes.size(); ++i) {
    const auto& t = m.tubes[i];
    if (!m.isActive(t.tube.id)) continue;
    json j;
    j["id"] = t.tube.id;
    j["status"] = t.status.ok() ? "ok" : toString(t.status.code);
    if (t.groomed && t.branching) {
      j["source"] = "root distance";
      j["eigenvalues"] = json::array();
      j["flipped"] = m.params.flipAll != (m.params.flipTubes.count(t.tube.id) > 0);
    } else if (t.groomed) {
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

}  // namespace hairtubes
