// Thin embind glue over hairtubes::Pipeline (declared for TypeScript in hairtubes.d.ts).
// Types in: typed arrays and JSON strings. Out: JSON status/records, or heap views the caller copies once.
// No C++ exception crosses into JS: every entry point turns one into a status record.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "hairtubes/io.h"
#include "hairtubes/pipeline.h"
#include "hairtubes/version.h"

namespace {

using emscripten::val;
using hairtubes::Status;
using hairtubes::StatusCode;
using nlohmann::json;

std::string statusJson(const Status& s) {
  if (s.ok()) return R"({"ok":true})";
  // The readers quote input escaped (quote.h); `replace` keeps any other stray byte from turning a specific
  // error into a type_error.
  return json{{"ok", false}, {"code", hairtubes::toString(s.code)}, {"message", s.message}, {"tube", s.tube}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

template <class F>
std::string guarded(F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    return statusJson(Status::error(StatusCode::Internal, "out of memory"));
  } catch (const std::exception& e) {
    return statusJson(Status::error(StatusCode::Internal, std::string("internal error: ") + e.what()));
  } catch (...) {
    return statusJson(Status::error(StatusCode::Internal, "internal error"));
  }
}

// Copy a JS typed array into a C++ vector with one TypedArray.set (no per-element crossing).
template <class T>
std::vector<T> copyIn(const val& array) {
  const size_t n = array["length"].as<size_t>();
  std::vector<T> out(n);
  if (n) val(emscripten::typed_memory_view(n, out.data())).call<void>("set", array);
  return out;
}

template <class T>
val view(const std::vector<T>& v) {
  return val(emscripten::typed_memory_view(v.size(), v.data()));
}

class PipelineBinding {
 public:
  std::string loadMesh(const val& bytes, const std::string& format) {
    return guarded([&] {
      const std::vector<uint8_t> data = copyIn<uint8_t>(bytes);
      const std::string_view text(reinterpret_cast<const char*>(data.data()), data.size());
      return statusJson(pipeline_.loadMesh(text, format));
    });
  }

  std::string loadIndexed(const val& positions, const val& indices, const val& faceSizes, const val& uvs,
                          const val& colors) {
    return guarded([&] {
      const std::vector<float> p = copyIn<float>(positions);
      const std::vector<uint32_t> idx = copyIn<uint32_t>(indices);
      const std::vector<uint32_t> sizes = copyIn<uint32_t>(faceSizes);
      const std::vector<float> uv = copyIn<float>(uvs);
      const std::vector<float> col = copyIn<float>(colors);
      if (p.size() % 3) return statusJson(Status::error(StatusCode::InvalidArgument, "positions length is not a multiple of 3"));
      const size_t nv = p.size() / 3;
      if (!uv.empty() && uv.size() != nv * 2) return statusJson(Status::error(StatusCode::InvalidArgument, "uvs must have 2 values per vertex"));
      if (!col.empty() && col.size() != nv * 3) return statusJson(Status::error(StatusCode::InvalidArgument, "colors must have 3 values per vertex"));
      hairtubes::Result<hairtubes::PolyMesh> mesh = hairtubes::meshFromIndexed(
          p.data(), nv, idx.data(), idx.size(), sizes.empty() ? nullptr : sizes.data(), sizes.size(),
          uv.empty() ? nullptr : uv.data(), col.empty() ? nullptr : col.data());
      if (!mesh.ok()) return statusJson(mesh.status);
      return statusJson(pipeline_.loadPolyMesh(std::move(mesh.value)));
    });
  }

  std::string setParams(const std::string& text) {
    return guarded([&] {
      hairtubes::Result<hairtubes::GroomParams> p = hairtubes::parseParams(text, pipeline_.params());
      if (!p.ok()) return statusJson(p.status);
      return statusJson(pipeline_.setParams(p.value));
    });
  }

  std::string params() const { return hairtubes::paramsToJson(pipeline_.params()); }

  // The parameter table (params.h): the app's link schema and the UI's ranges are built from it.
  std::string schema() const { return hairtubes::paramSchemaJson(); }

  std::string setActiveTubes(const std::string& text) {
    return guarded([&] {
      json ids = json::parse(text, nullptr, false);
      if (ids.is_discarded() || !ids.is_array()) {
        return statusJson(Status::error(StatusCode::InvalidArgument, "active tubes: expected a JSON array of ids"));
      }
      std::vector<int> out;
      for (const json& id : ids) {
        if (!id.is_number_integer() || id.get<long long>() < 0) {
          return statusJson(Status::error(StatusCode::InvalidArgument, "active tubes: ids are non-negative integers"));
        }
        out.push_back(id.get<int>());
      }
      active_ = out;
      pipeline_.setActiveTubes(std::move(out));
      return statusJson(Status::success());
    });
  }

  // Pipeline::setStyleDeferred: the next runs write styled positions only for the description's explicit
  // strands (the rest is expanded on the GPU); stats() then has "checksum": "".
  void setStyleDeferred(bool deferred) { pipeline_.setStyleDeferred(deferred); }

  std::string run() {
    if (abortOnTube_ >= 0 && grooms(abortOnTube_)) std::abort();
    return guarded([&] { return statusJson(pipeline_.run()); });
  }

  // A test facility, never set by the app itself (README: window.hairtubes.debug): the next run() that grooms
  // this tube aborts the runtime (as an out-of-memory abort does), so the page's crash path can be exercised on a
  // real abort. -1 turns it off; the app's worker arms it for one request at most.
  void debugAbortOnTube(int tube) { abortOnTube_ = tube < 0 ? -1 : tube; }

  int tubeCount() const { return int(pipeline_.tubeCount()); }
  std::string report() const {
    return guarded([&] { return pipeline_.reportJson(); });
  }
  std::string stats() const {
    return guarded([&] { return pipeline_.statsJson(); });
  }
  std::string statsWithoutChecksum() const {
    return guarded([&] { return pipeline_.statsJsonWithoutChecksum(); });
  }
  std::string field() const {
    return guarded([&] { return pipeline_.fieldJson(); });
  }
  std::string counters() const { return hairtubes::countersToJson(pipeline_.counters()); }
  std::string matrixMarket(bool mass) const {
    return guarded([&] { return pipeline_.matrixMarket(mass); });
  }
  std::string fileVertexMap() const {
    return guarded([&] { return pipeline_.fileVertexMapJson(); });
  }

  uint32_t bufferVersion(const std::string& name) const { return pipeline_.bufferVersion(name); }

  // The box of the last run's positions (positionsBox): six numbers, made here in a few ms where a JS pass over a
  // worker's copy took ~20 ns a point.
  val positionsBox() const {
    const std::array<float, 6> box = pipeline_.positionsBox();
    val out = val::array();
    for (float v : box) out.call<void>("push", double(v));
    return out;
  }

  // The tube's expansion descriptions after the last run (docs/method.md §12c) as 32-bit words: the number of
  // strand sets, then per set its length in words and its packed words (expansion.h). A view into the heap,
  // valid until the next call: the caller copies it. Empty when the tube was not groomed.
  val expansion(int tube) {
    expansionWords_.clear();
    try {
      pipeline_.expansionWords(tube, expansionWords_);
    } catch (...) {  // std::bad_alloc: no description rather than a throw across the boundary
      expansionWords_.clear();
    }
    return view(expansionWords_);
  }

  // The last run's strand sets in buffer order (Pipeline::pointSpan): their count, one set's point count, and one
  // set's positions, t or width as a view into the heap. With the style on the set is styled when read, into one
  // scratch: the view is valid until the next call (copy it), and reading the set's other arrays right after styles
  // nothing again. JS concatenates them into its one copy, so the core never holds the concatenation
  // (buffer('positions') makes it: a second copy of the points) nor a styled copy of the groom.
  uint32_t pointSpanCount() const { return uint32_t(pipeline_.pointSpanCount()); }
  uint32_t pointSpanPoints(uint32_t index) const { return uint32_t(pipeline_.pointSpanPoints(index)); }
  val pointSpan(const std::string& name, uint32_t index) const {
    if (index >= pipeline_.pointSpanCount()) return val::null();
    if (name != "positions" && name != "t" && name != "width") return val::null();
    const hairtubes::PointSpan s = pipeline_.pointSpan(index, name == "width");
    if (s.points != pipeline_.pointSpanPoints(index)) return val::null();  // its styling found no memory
    if (name == "positions") return val(emscripten::typed_memory_view(s.points * 3, s.positions));
    if (name == "t") return val(emscripten::typed_memory_view(s.points, s.t));
    return val(emscripten::typed_memory_view(s.points, s.width));
  }

  // Strands [first, first + count) of set `index` only (count clipped to the set), as pointSpan: with the style on
  // only those strands are styled. A pool worker that sends one part of a huge tube reads its part so.
  val pointSpanWindow(const std::string& name, uint32_t index, uint32_t first, uint32_t count) const {
    if (index >= pipeline_.pointSpanCount()) return val::null();
    if (name != "positions" && name != "t" && name != "width") return val::null();
    const size_t strands = pipeline_.strandSpan(index).strands;
    const size_t points = pipeline_.pointSpanPoints(index);
    const size_t from = std::min<size_t>(first, strands), n = std::min<size_t>(count, strands - from);
    static const float kNone = 0;
    if (n == 0) return val(emscripten::typed_memory_view(size_t(0), &kNone));
    const hairtubes::PointSpan s = pipeline_.pointSpan(index, from, n, name == "width");
    if (s.points != n * (points / strands)) return val::null();  // its styling found no memory
    if (name == "positions") return val(emscripten::typed_memory_view(s.points * 3, s.positions));
    if (name == "t") return val(emscripten::typed_memory_view(s.points, s.t));
    return val(emscripten::typed_memory_view(s.points, s.width));
  }

  // The box (positionsBox) of pointSpanWindow's positions: read right after them, nothing is styled again.
  val pointSpanWindowBox(uint32_t index, uint32_t first, uint32_t count) const {
    const size_t strands = index < pipeline_.pointSpanCount() ? pipeline_.strandSpan(index).strands : 0;
    const size_t from = std::min<size_t>(first, strands), n = std::min<size_t>(count, strands - from);
    const hairtubes::PointSpan s = n > 0 ? pipeline_.pointSpan(index, from, n, false) : hairtubes::PointSpan{};
    const std::array<float, 6> box = hairtubes::positionsBox(s.positions, s.points);
    val out = val::array();
    for (float v : box) out.call<void>("push", double(v));
    return out;
  }

  // Set `index`'s r, theta (strands), rootUV (× 2) or color (× 3), views into the set's own arrays: concatenated in
  // index order they are buffer(name), which the core would have to copy them all to make.
  uint32_t strandSpanStrands(uint32_t index) const { return uint32_t(pipeline_.strandSpan(index).strands); }
  val strandSpan(const std::string& name, uint32_t index) const {
    const hairtubes::StrandSpan s = pipeline_.strandSpan(index);
    if (index >= pipeline_.pointSpanCount()) return val::null();
    if (name == "r") return val(emscripten::typed_memory_view(s.strands, s.r));
    if (name == "theta") return val(emscripten::typed_memory_view(s.strands, s.theta));
    if (name == "rootUV") return val(emscripten::typed_memory_view(s.strands * 2, s.rootUV));
    if (name == "color") return val(emscripten::typed_memory_view(s.strands * 3, s.color));
    return val::null();
  }

  val buffer(const std::string& name) const {
    // The points only concatenated when asked for (a copy of them all); so are the sets' r, θ, root UV and colour
    // (strandSpan), the rest of the per-strand arrays as they are.
    if (name == "positions") return view(pipeline_.buffers().positions);
    if (name == "t") return view(pipeline_.buffers().t);
    if (name == "width") return view(pipeline_.buffers().width);
    // offsets, tube, flags and clump as the run wrote them: reading them never concatenates the attributes (the
    // session copies those span by span, strandSpan).
    const hairtubes::StrandBuffers& labels = pipeline_.strandLabels();
    if (name == "offsets") return view(labels.offsets);
    if (name == "tube") return view(labels.tube);
    if (name == "flags") return view(labels.flags);
    if (name == "clump") return view(labels.clump);
    const hairtubes::StrandBuffers& b = pipeline_.strandArrays();
    if (name == "r") return view(b.r);
    if (name == "theta") return view(b.theta);
    if (name == "rootUV") return view(b.rootUV);
    if (name == "color") return view(b.color);
    // Only a debug layer's name reads the layers (built on first read after a run: Pipeline::debug), and only a
    // mesh display layer's builds those (a worker that does not show the mesh never holds them).
    if (name == "meshPositions") return view(pipeline_.debug().meshPositions);
    if (name == "meshTriangles") return view(pipeline_.debug().meshTriangles);
    if (name == "meshEdges") return view(pipeline_.debug().meshEdges);
    const hairtubes::DebugLayers& d = pipeline_.groomDebug();
    if (name == "vertexTube") return view(d.vertexTube);
    if (name == "field") return view(d.field);
    if (name == "isolinePoints") return view(d.isolinePoints);
    if (name == "isolineOffsets") return view(d.isolineOffsets);
    if (name == "ringPoints") return view(d.ringPoints);
    if (name == "ringOffsets") return view(d.ringOffsets);
    if (name == "medialPoints") return view(d.medialPoints);
    if (name == "medialOffsets") return view(d.medialOffsets);
    if (name == "isolineFlags") return view(d.isolineFlags);
    if (name == "ringFlags") return view(d.ringFlags);
    if (name == "geodesic") return view(d.geodesic);
    if (name == "cellPoints") return view(d.cellPoints);
    if (name == "cellOffsets") return view(d.cellOffsets);
    if (name == "cellTube") return view(d.cellTube);
    if (name == "subTubeRingPoints") return view(d.subTubeRingPoints);
    if (name == "subTubeRingOffsets") return view(d.subTubeRingOffsets);
    if (name == "subTubeInfo") return view(d.subTubeInfo);
    if (name == "segment") return view(d.segment);
    return val::null();
  }

 private:
  bool grooms(int tube) const {
    if (size_t(tube) >= pipeline_.tubeCount()) return false;
    return active_.empty() || std::find(active_.begin(), active_.end(), tube) != active_.end();
  }

  hairtubes::Pipeline pipeline_;
  std::vector<uint32_t> expansionWords_;
  std::vector<int> active_;
  int abortOnTube_ = -1;
};

std::string version() { return hairtubes::version(); }

}  // namespace

EMSCRIPTEN_BINDINGS(hairtubes) {
  emscripten::function("version", &version);
  emscripten::class_<PipelineBinding>("Pipeline")
      .constructor<>()
      .function("loadMesh", &PipelineBinding::loadMesh)
      .function("loadIndexed", &PipelineBinding::loadIndexed)
      .function("setParams", &PipelineBinding::setParams)
      .function("params", &PipelineBinding::params)
      .function("schema", &PipelineBinding::schema)
      .function("setActiveTubes", &PipelineBinding::setActiveTubes)
      .function("setStyleDeferred", &PipelineBinding::setStyleDeferred)
      .function("run", &PipelineBinding::run)
      .function("tubeCount", &PipelineBinding::tubeCount)
      .function("report", &PipelineBinding::report)
      .function("stats", &PipelineBinding::stats)
      .function("field", &PipelineBinding::field)
      .function("counters", &PipelineBinding::counters)
      .function("matrixMarket", &PipelineBinding::matrixMarket)
      .function("fileVertexMap", &PipelineBinding::fileVertexMap)
      .function("buffer", &PipelineBinding::buffer)
      .function("bufferVersion", &PipelineBinding::bufferVersion)
      .function("positionsBox", &PipelineBinding::positionsBox)
      .function("pointSpanCount", &PipelineBinding::pointSpanCount)
      .function("pointSpanPoints", &PipelineBinding::pointSpanPoints)
      .function("pointSpanWindow", &PipelineBinding::pointSpanWindow)
      .function("pointSpanWindowBox", &PipelineBinding::pointSpanWindowBox)
      .function("pointSpan", &PipelineBinding::pointSpan)
      .function("strandSpanStrands", &PipelineBinding::strandSpanStrands)
      .function("strandSpan", &PipelineBinding::strandSpan)
      .function("expansion", &PipelineBinding::expansion)
      .function("statsWithoutChecksum", &PipelineBinding::statsWithoutChecksum)
      .function("debugAbortOnTube", &PipelineBinding::debugAbortOnTube);
}
