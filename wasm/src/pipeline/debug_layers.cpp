// One job: the viewer's and the education mode's debug layers (pipeline.h, DebugLayers) — the mesh layers built
// once per load, when first read, and the per-groom layers (field values, traced isolines, rings, geodesic
// distance, medial axes, fracture cell outlines, sub-tube rings) rebuilt with the strand buffers. They never change
// strands.
#include <algorithm>
#include <limits>
#include <utility>

#include "hairtubes/chunked.h"
#include "pipeline_state.h"

namespace hairtubes {
namespace {

void appendPoints(std::vector<float>& dst, const std::vector<Vec3>& pts) {
  for (const Vec3& p : pts) {
    dst.push_back(float(p.x()));
    dst.push_back(float(p.y()));
    dst.push_back(float(p.z()));
  }
}

// One tube's (or segment's) traced isolines, rings and medial axis.
void appendRingLayers(const RingSet& rs, DebugLayers& d) {
  for (size_t i = 0; i < rs.tracedIsolines.size(); ++i) {
    const Isoline& line = rs.tracedIsolines[i];
    appendPoints(d.isolinePoints, line.points);
    if (line.closed && !line.points.empty()) appendPoints(d.isolinePoints, {line.points.front()});
    d.isolineOffsets.push_back(uint32_t(d.isolinePoints.size() / 3));
    const bool kept = i < rs.tracedKept.size() && rs.tracedKept[i];
    d.isolineFlags.push_back((line.closed ? 1u : 0u) | (kept ? 2u : 0u));
  }
  for (const Ring& ring : rs.rings) {
    appendPoints(d.ringPoints, ring.points);
    d.ringOffsets.push_back(uint32_t(d.ringPoints.size() / 3));
    d.ringFlags.push_back((ring.interpolated ? 1u : 0u) | (ring.pole ? 2u : 0u) | (ring.flat ? 4u : 0u));
  }
  appendPoints(d.medialPoints, rs.medialAxis);
  d.medialOffsets.push_back(uint32_t(d.medialPoints.size() / 3));
}

}  // namespace

// A branching tube's layers: the distance from its root as the field (normalised), each segment's traced
// isolines, rings and medial axis, and which segment each vertex lies in (the education mode's segmentation).
void Pipeline::Impl::appendBranching(const TubeState& t, DebugLayers& d, std::vector<uint32_t>& written) const {
  const SegmentTree& tree = t.tree.value;
  const double dmax = tree.distance.size() ? tree.distance.maxCoeff() : 0.0;
  for (size_t v = 0; v < t.tube.cleanVertex.size() && v < size_t(tree.distance.size()); ++v) {
    if (cleanVertexTube[t.tube.cleanVertex[v]] != t.tube.id) continue;  // a vertex shared by split pieces
    written.push_back(t.tube.cleanVertex[v]);
    d.field[t.tube.cleanVertex[v]] = float(dmax > 0 ? tree.distance[Eigen::Index(v)] / dmax : 0.0);
    if (tree.vertexSegment[v] >= 0) d.segment[t.tube.cleanVertex[v]] = float(tree.vertexSegment[v]);
  }
  for (const RingSet& rs : t.segmentRings.value) appendRingLayers(rs, d);
}

void Pipeline::Impl::buildMeshLayers() {
  DebugLayers& d = debug;
  const PolyMesh& mesh = clean.mesh;
  d.meshPositions.reserve(mesh.vertexCount() * 3);
  appendPoints(d.meshPositions, mesh.positions);
  // Display triangulation: a fan from corner 0 (the viewer's shading only; the core uses polygons).
  d.meshTriangles.reserve(3 * (mesh.faceVerts.size() - std::min(mesh.faceVerts.size(), 2 * mesh.faceCount())));
  forChunks(mesh.faceCount(), [&](size_t f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.faceSize(f);
    for (size_t i = 1; i + 1 < n; ++i) {
      d.meshTriangles.push_back(v[0]);
      d.meshTriangles.push_back(v[i]);
      d.meshTriangles.push_back(v[i + 1]);
    }
  });
  // Sorted and unique, bucketed by the lower vertex (a counting sort; each vertex has few edges): the order of
  // one std::sort, in linear time. The faces are read twice (count, then place) rather than stored as pairs.
  std::vector<uint32_t> start(mesh.vertexCount() + 1, 0), others(mesh.faceVerts.size());
  auto forEachEdge = [&](auto fn) {
    forChunks(mesh.faceCount(), [&](size_t f) {
      const uint32_t* v = mesh.face(f);
      const size_t n = mesh.faceSize(f);
      for (size_t i = 0; i < n; ++i) {
        const uint32_t a = v[i], b = v[i + 1 < n ? i + 1 : 0];
        fn(std::min(a, b), std::max(a, b));
      }
    });
  };
  forEachEdge([&](uint32_t lo, uint32_t) { ++start[lo + 1]; });
  for (size_t v = 0; v < mesh.vertexCount(); ++v) start[v + 1] += start[v];
  std::vector<uint32_t> at(start.begin(), start.end() - 1);
  forEachEdge([&](uint32_t lo, uint32_t hi) { others[at[lo]++] = hi; });
  d.meshEdges.reserve(others.size());
  forChunks(mesh.vertexCount(), [&](size_t v) {
    uint32_t* b = others.data() + start[v];
    uint32_t* e = others.data() + start[v + 1];
    std::sort(b, e);
    for (uint32_t* w = b; w < e; ++w) {
      if (w > b && *w == *(w - 1)) continue;
      d.meshEdges.push_back(uint32_t(v));
      d.meshEdges.push_back(*w);
    }
  });
}

void Pipeline::Impl::rebuildDynamicDebug() {
  DebugLayers& d = debug;
  debugStale = false;
  const size_t vertices = clean.mesh.vertexCount();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // The per-vertex layers are NaN but where the last rebuild wrote: only those go back to NaN when the size holds.
  const auto reset = [&](std::vector<float>& layer, size_t size) {
    if (layer.size() != size) {
      layer.assign(size, nan);
      return;
    }
    for (uint32_t v : debugVertexWritten)
      if (v < size) layer[v] = nan;
  };
  reset(d.field, vertices);
  reset(d.geodesic, debugHasGeodesic ? vertices : 0);
  reset(d.segment, vertices);
  debugVertexWritten.clear();
  d.isolinePoints.clear();
  d.isolineOffsets.assign(1, 0);
  d.isolineFlags.clear();
  d.ringPoints.clear();
  d.ringOffsets.assign(1, 0);
  d.ringFlags.clear();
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
    if (t.branching) {
      appendBranching(t, d, debugVertexWritten);
      continue;
    }
    // Per clean vertex: the owner's value (cleanVertexTube), where split pieces share a vertex.
    for (size_t v = 0; v < t.tube.cleanVertex.size(); ++v) {
      if (cleanVertexTube[t.tube.cleanVertex[v]] != t.tube.id) continue;
      debugVertexWritten.push_back(t.tube.cleanVertex[v]);
      d.field[t.tube.cleanVertex[v]] = float(t.oriented.values[Eigen::Index(v)]);
    }
    appendRingLayers(t.rings.value, d);
    if (debugHasGeodesic && size_t(t.geodesic.size()) >= t.tube.cleanVertex.size()) {
      for (size_t v = 0; v < t.tube.cleanVertex.size(); ++v)
        if (cleanVertexTube[t.tube.cleanVertex[v]] == t.tube.id)
          d.geodesic[t.tube.cleanVertex[v]] = float(t.geodesic[Eigen::Index(v)]);
    }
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

}  // namespace hairtubes
