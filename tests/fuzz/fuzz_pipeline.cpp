// libFuzzer target: the whole pipeline, bytes → groom. The first bytes choose small counts (hairs, isolines,
// points per ring, style and fracture switches); the rest is an OBJ or PLY file. Every run gives consistent
// buffers and records that parse, or clean statuses.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "hairtubes/params.h"
#include "hairtubes/pipeline.h"

using namespace hairtubes;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;  // small meshes: thousands of runs per second matter more than size
  FuzzedDataProvider in(data, size);
  GroomParams g;
  g.strands.hairsPerTube = in.ConsumeIntegralInRange(1, 48);
  g.rings.autoIsolines = in.ConsumeBool();
  g.rings.isolines = in.ConsumeIntegralInRange(3, 12);
  g.rings.pointsPerRing = in.ConsumeIntegralInRange(4, 12);
  g.rings.denseValues = 16;
  g.strands.upsample = in.ConsumeIntegralInRange(1, 2);
  g.strands.smoothingIterations = in.ConsumeIntegralInRange(0, 2);
  g.flipAll = in.ConsumeBool();
  g.fracture.enabled = in.ConsumeBool();
  g.fracture.cells = in.ConsumeIntegralInRange(1, 4);
  if (in.ConsumeBool()) {
    g.style.clump.count = in.ConsumeIntegralInRange(0, 3);
    g.style.frizz.amplitude = in.ConsumeProbability<double>();
    g.style.strays.percent = 50 * in.ConsumeProbability<double>();
  }
  g.geodesic = in.ConsumeBool();
  g.limits.tubeVertices = 3000;
  g.limits.strandMemoryGB = 0.05;
  const std::string format = in.ConsumeBool() ? "ply" : "auto";
  const std::string bytes = in.ConsumeRemainingBytesAsString();

  Pipeline p;
  const Status loaded = p.loadMesh(bytes, format);
  fuzzcheck::status(loaded);
  if (!loaded.ok()) return 0;
  const Status set = p.setParams(g);
  fuzzcheck::expect(set.ok(), "the fuzz params were refused", set.message);
  const Status ran = p.run();
  fuzzcheck::status(ran);
  for (const Status& t : p.tubeStatuses()) {
    fuzzcheck::status(t);
    fuzzcheck::expect(t.ok() || t.code != StatusCode::Internal, "a tube failed with internal", t.message);
  }
  const StrandBuffers& b = p.buffers();
  const size_t strands = b.offsets.empty() ? 0 : b.offsets.size() - 1;
  fuzzcheck::expect(b.offsets.empty() || b.offsets[0] == 0, "offsets must start at 0");
  for (size_t i = 0; i < strands; ++i) fuzzcheck::expect(b.offsets[i] < b.offsets[i + 1], "an empty strand");
  const size_t points = strands ? b.offsets.back() : 0;
  fuzzcheck::expect(b.positions.size() == 3 * points && b.t.size() == points && b.width.size() == points,
                    "per-point buffers of the wrong size");
  fuzzcheck::expect(b.tube.size() == strands && b.flags.size() == strands && b.r.size() == strands &&
                        b.rootUV.size() == 2 * strands && b.color.size() == 3 * strands,
                    "per-strand buffers of the wrong size");
  for (uint32_t id : b.tube) fuzzcheck::expect(id < p.tubeCount(), "a strand of no tube");
  // A window of a set's strands (a pool worker's part of a split tube) holds those strands' points of the whole.
  size_t at = 0;
  for (size_t i = 0; i < p.pointSpanCount(); ++i) {
    const size_t S = p.strandSpan(i).strands, points = p.pointSpanPoints(i), P = S > 0 ? points / S : 0;
    const size_t cuts[][2] = {{0, S / 2}, {S / 2, S - S / 2}, {S / 3, 1}};
    for (const auto& cut : cuts) {
      const PointSpan w = p.pointSpan(i, cut[0], cut[1]);
      const size_t n = cut[0] < S ? std::min(cut[1], S - cut[0]) * P : 0;
      fuzzcheck::expect(w.points == n, "a window of the wrong size");
      if (n == 0 || w.points != n) continue;
      const size_t from = at + cut[0] * P;
      fuzzcheck::expect(std::memcmp(w.positions, b.positions.data() + 3 * from, 3 * n * sizeof(float)) == 0 &&
                            std::memcmp(w.t, b.t.data() + from, n * sizeof(float)) == 0 &&
                            std::memcmp(w.width, b.width.data() + from, n * sizeof(float)) == 0,
                        "a window's points are not the whole read's");
    }
    at += points;
  }
  // The records the CLI and the page read: written without throwing (their JSON is nlohmann's own dump; parsing
  // it here would double this target's build).
  for (const std::string& record : {p.statsJson(), p.reportJson(), p.fieldJson()})
    fuzzcheck::expect(record.size() > 2 && record.front() == '{' && record.back() == '}', "a record that is no object");
  return 0;
}
