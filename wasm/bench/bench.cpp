// Native benchmark of the groom pipeline on the benchmark groom (docs/method.md §13): cold (bytes → strand buffers),
// per stage and per tube, two restyles on the cached parameterization (with the stage counters that prove no
// eigen re-solve), the single-tube parameterization figure, and peak memory. wasm/bench/benchWasm.ts runs the
// same scenarios on the wasm build and puts the two side by side; it reads this program's --json output.
//
//   hairtubes_bench [--json] [--tubes N] [--repeat K]   the benchmark (K runs of each scenario, medians reported)
//   hairtubes_bench --groom FILE [--tubes N] ...         the same on a groom file (tubes 0…N−1 active when N is less
//                                                         than its count): what the wasm bench loads, so the two
//                                                         builds groom identical input and their checksums compare
//   hairtubes_bench --checksum FILE [--style P.json]     groom FILE (default params, or P's), print the stats checksum
//   hairtubes_bench --checksum FILE ... --attributes     the same, then FNV-1a of the t and width arrays on one line
//                                                         each ("t fnv1a32:…", "width fnv1a32:…"), for native = wasm
//                                                         of every per-point array, not the positions alone
#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/laplacian.h"
#include "hairtubes/mesh.h"
#include "hairtubes/pipeline.h"
#include "tubegen.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json summary(const std::vector<double>& v) {
  if (v.empty()) return {{"mean", 0}, {"median", 0}, {"max", 0}, {"n", 0}};
  double sum = 0;
  for (double x : v) sum += x;
  return {{"mean", sum / double(v.size())},
          {"median", median(v)},
          {"max", *std::max_element(v.begin(), v.end())},
          {"n", v.size()}};
}

double peakRssMB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports kilobytes
}

hairtubes::GroomParams paramsOrDie(const std::string& text, const hairtubes::GroomParams& base) {
  hairtubes::Result<hairtubes::GroomParams> p = hairtubes::parseParams(text, base);
  if (!p.ok()) {
    std::cerr << "hairtubes_bench: bad params " << text << ": " << p.status.message << "\n";
    std::exit(1);
  }
  return p.value;
}

void checkOrDie(const hairtubes::Status& s, const char* what) {
  if (!s.ok()) {
    std::cerr << "hairtubes_bench: " << what << ": " << s.message << "\n";
    std::exit(1);
  }
}

json countersJson(const hairtubes::StageCounters& c) {
  return {{"loads", c.loads},   {"operators", c.operators}, {"eigenSolves", c.eigenSolves}, {"fields", c.fields},
          {"rings", c.rings},   {"strands", c.strands},     {"buffers", c.buffers}};
}

json counterDelta(const hairtubes::StageCounters& a, const hairtubes::StageCounters& b) {
  return {{"loads", b.loads - a.loads},         {"operators", b.operators - a.operators},
          {"eigenSolves", b.eigenSolves - a.eigenSolves}, {"fields", b.fields - a.fields},
          {"rings", b.rings - a.rings},         {"strands", b.strands - a.strands},
          {"buffers", b.buffers - a.buffers}};
}

const char* kStageNames[] = {"load", "operators", "field", "rings", "strands", "style", "segments", "buffers", "run"};
const char* kTubeStageNames[] = {"operators", "field", "rings", "strands"};

// Per-stage medians over runs of the stats' totals.ms.
json stageMedians(const std::vector<json>& stats) {
  json out = json::object();
  for (const char* name : kStageNames) {
    std::vector<double> v;
    for (const json& s : stats) v.push_back(s["totals"]["ms"][name].get<double>());
    out[name] = median(v);
  }
  return out;
}

// Per tube mean/median/max of each stage, and of the parameterization (operators + field + rings), from one run.
json perTube(const json& stats) {
  json out = json::object();
  std::vector<double> param, opsField;
  for (const char* name : kTubeStageNames) {
    std::vector<double> v;
    for (const json& t : stats["tubes"]) v.push_back(t["ms"][name].get<double>());
    out[name] = summary(v);
  }
  for (const json& t : stats["tubes"]) {
    const json& ms = t["ms"];
    opsField.push_back(ms["operators"].get<double>() + ms["field"].get<double>());
    // A branching tube's segmentation is part of its parameterization (docs/method.md §3b).
    param.push_back(opsField.back() + ms["rings"].get<double>() + ms.value("segments", 0.0));
  }
  out["operatorsAndField"] = summary(opsField);
  out["parameterization"] = summary(param);
  return out;
}

// One memory pass (issue 11): write a float32 array the size of the positions buffer once, the value depending on
// the index so the stores stay. First a pass that faults the pages in, then `passes` timed ones (median): what one
// write of the strand buffers costs at best in this runtime, the unit the figures are also given in.
json memoryPass(size_t floats, int passes) {
  std::vector<float> a(floats);
  auto pass = [&](float salt) {
    const auto start = Clock::now();
    float* p = a.data();
    for (size_t i = 0; i < floats; ++i) p[i] = float(i & 1023) + salt;
    volatile float sink = p[floats / 2];
    (void)sink;
    return msSince(start);
  };
  const double firstMs = floats ? pass(0.5f) : 0;
  std::vector<double> runs;
  for (int k = 0; k < passes && floats; ++k) runs.push_back(pass(float(k)));
  return {{"ms", median(runs)}, {"firstMs", firstMs}, {"bytes", floats * sizeof(float)}, {"runs", runs}};
}

// Beside a scenario's ms figures: each as a multiple of the memory pass, and the point-proportional ones (the
// whole scenario and its strands, style, buffers and run stages) in ns per point of the groom.
void annotate(json& scenario, double passMs, double points) {
  const double ms = scenario["ms"].get<double>();
  scenario["xMemoryPass"] = passMs > 0 ? json(ms / passMs) : json(nullptr);
  scenario["nsPerPoint"] = points > 0 ? json(ms * 1e6 / points) : json(nullptr);
  json x = json::object(), ns = json::object();
  for (auto it = scenario["stages"].begin(); it != scenario["stages"].end(); ++it) {
    x[it.key()] = passMs > 0 ? json(it->get<double>() / passMs) : json(nullptr);
    if (it.key() == "strands" || it.key() == "style" || it.key() == "buffers" || it.key() == "run")
      ns[it.key()] = points > 0 ? json(it->get<double>() * 1e6 / points) : json(nullptr);
  }
  scenario["stagesXMemoryPass"] = x;
  scenario["stagesNsPerPoint"] = ns;
}

struct Options {
  bool json = false;
  int tubes = 100;
  int repeat = 1;
  std::string checksumFile;
  std::string styleFile;  // --checksum with params (a style file), the CLI's --style
  bool attributes = false;  // --checksum: the t and width checksums too
  std::string groomFile;
};

[[noreturn]] void usage(const std::string& problem) {
  std::cerr << "hairtubes_bench: " << problem << "\n"
            << "usage: hairtubes_bench [--json] [--tubes N] [--repeat K] [--groom FILE] | --checksum FILE [--style PARAMS.json] [--attributes]\n";
  std::exit(2);
}

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage("option " + a + " needs a value");
      return argv[++i];
    };
    auto positive = [&](const std::string& v) {
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || n < 1 || n > 100000) usage("option " + a + " expects a positive integer, got '" + v + "'");
      return int(n);
    };
    if (a == "--json") o.json = true;
    else if (a == "--tubes") o.tubes = positive(value());
    else if (a == "--repeat") o.repeat = positive(value());
    else if (a == "--checksum") o.checksumFile = value();
    else if (a == "--attributes") o.attributes = true;
    else if (a == "--style") o.styleFile = value();
    else if (a == "--groom") o.groomFile = value();
    else if (a == "-h" || a == "--help") {
      std::cout << "usage: hairtubes_bench [--json] [--tubes N] [--repeat K] [--groom FILE] | --checksum FILE\n";
      std::exit(0);
    } else usage("unknown option '" + a + "'");
  }
  return o;
}

// --checksum FILE: the native reference for the CLI test's native-vs-wasm byte identity.
std::string readFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "hairtubes_bench: cannot read " << path << "\n";
    std::exit(1);
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

int checksumMode(const std::string& path, const std::string& stylePath, bool attributes) {
  const std::string text = readFileOrDie(path);
  std::string format = "auto";
  const auto dot = path.find_last_of('.');
  if (dot != std::string::npos) {
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == "obj" || ext == "ply") format = ext;
  }
  hairtubes::Pipeline pipeline;
  const hairtubes::Status loaded = pipeline.loadMesh(text, format);
  if (!loaded.ok()) {
    std::cerr << "hairtubes_bench: " << path << ": " << loaded.message << "\n";
    return 1;
  }
  if (!stylePath.empty()) checkOrDie(pipeline.setParams(paramsOrDie(readFileOrDie(stylePath), pipeline.params())), "setParams");
  checkOrDie(pipeline.run(), "run");
  std::cout << json::parse(pipeline.statsJson())["checksum"].get<std::string>() << "\n";
  if (attributes) {
    const hairtubes::StrandBuffers& b = pipeline.buffers();
    char line[64];
    std::snprintf(line, sizeof line, "t fnv1a32:%08x", hairtubes::fnv1a32(b.t.data(), b.t.size() * sizeof(float)));
    std::cout << line << "\n";
    std::snprintf(line, sizeof line, "width fnv1a32:%08x",
                  hairtubes::fnv1a32(b.width.data(), b.width.size() * sizeof(float)));
    std::cout << line << "\n";
  }
  return 0;
}

struct Restyle {
  const char* name;
  std::string changed, restored;  // params JSON: the change timed, and the way back (untimed)
};

// The style controls' restyles (shared with benchWasm.ts: keep the two lists equal).
const Restyle kStyleRestyles[] = {
    {"clump", R"({"clump":{"count":8,"strength":0.5}})", R"({"clump":{"count":0}})"},
    {"frizz", R"({"frizz":{"amplitude":0.1}})", R"({"frizz":{"amplitude":0}})"},
    {"strays", R"({"strays":{"percent":5}})", R"({"strays":{"percent":0}})"},
    {"fracture", R"({"fracture":{"enabled":true,"cells":5}})", R"({"fracture":{"enabled":false}})"},
};

// What the binding hands JS after a run: every strand set's points (no concatenation), styled as they are read
// when the style is on (Pipeline::pointSpan), so the figures hold the style's cost as they did when run() styled;
// their widths (made from t when read) only when the run moved the widths' version, as JS copies only what changed.
// `fresh`: the pipeline's first run (a cold groom), which reads everything.
void readPoints(const hairtubes::Pipeline& pipeline, bool fresh = false) {
  static std::map<const hairtubes::Pipeline*, uint32_t> widthVersions;  // as of each pipeline's last read
  uint32_t& last = widthVersions[&pipeline];
  const bool widths = fresh || pipeline.bufferVersion("width") != last;
  last = pipeline.bufferVersion("width");
  volatile float sink = 0;
  for (size_t i = 0; i < pipeline.pointSpanCount(); ++i) {
    const hairtubes::PointSpan s = pipeline.pointSpan(i, widths);
    if (s.points > 0) sink = s.positions[s.points * 3 - 1] + (widths ? s.width[s.points - 1] : 0.0f);
  }
  (void)sink;
}

json benchRestyle(hairtubes::Pipeline& pipeline, const Restyle& r, int repeat) {
  const hairtubes::StageCounters before = pipeline.counters();
  std::vector<double> runs;
  std::vector<json> stats;
  json delta;  // counters moved by the first timed change alone
  for (int k = 0; k < repeat; ++k) {
    const auto start = Clock::now();
    checkOrDie(pipeline.setParams(paramsOrDie(r.changed, pipeline.params())), "setParams");
    checkOrDie(pipeline.run(), "run");
    readPoints(pipeline);
    runs.push_back(msSince(start));
    stats.push_back(json::parse(pipeline.statsJsonWithoutChecksum()));
    if (k == 0) delta = counterDelta(before, pipeline.counters());
    checkOrDie(pipeline.setParams(paramsOrDie(r.restored, pipeline.params())), "setParams");
    checkOrDie(pipeline.run(), "run");
  }
  // Every change and restore of the loop must have left the parameterization alone too.
  const json loopDelta = counterDelta(before, pipeline.counters());
  auto untouched = [](const json& d) { return d["eigenSolves"] == 0 && d["fields"] == 0 && d["operators"] == 0; };
  return {{"change", json::parse(r.changed)},
          {"ms", median(runs)},
          {"runs", runs},
          {"stages", stageMedians(stats)},
          {"counterDelta", delta},
          {"counterDeltaAllRuns", loopDelta},
          {"noEigenResolve", untouched(delta) && untouched(loopDelta)},
          {"strands", stats.front()["totals"]["strands"]},
          {"points", stats.front()["totals"]["points"]}};
}

// docs/method.md §13's single-tube figure: a bent, tapered 24×96 quad tube, operators + field, called directly.
json benchSingleTube(int repeat) {
  tubegen::TubeSpec spec;
  spec.around = 24;
  spec.along = 96;
  spec.bend = 1.2;
  spec.tipRadius = 0.1;
  const hairtubes::PolyMesh mesh = tubegen::makeTube(spec);
  hairtubes::Result<hairtubes::CleanMesh> clean = hairtubes::cleanMesh(mesh);
  checkOrDie(clean.status, "cleanMesh");
  std::vector<hairtubes::Tube> tubes = hairtubes::splitTubes(clean.value);
  if (tubes.size() != 1) {
    std::cerr << "hairtubes_bench: the single-tube mesh split into " << tubes.size() << " tubes\n";
    std::exit(1);
  }
  const hairtubes::Tube& tube = tubes.front();
  const hairtubes::Topology topo = hairtubes::analyzeTopology(tube.mesh);
  std::vector<double> ops, field, total;
  std::string source;
  for (int k = 0; k < std::max(repeat, 1); ++k) {
    const auto t0 = Clock::now();
    const hairtubes::Operators operators = hairtubes::buildOperators(tube.mesh, 1.5);
    const double opsMs = msSince(t0);
    const auto t1 = Clock::now();
    hairtubes::Result<hairtubes::TubeField> f = hairtubes::computeField(tube, topo, operators, hairtubes::FieldParams{});
    const double fieldMs = msSince(t1);
    checkOrDie(f.status, "computeField");
    source = f.value.source;
    ops.push_back(opsMs);
    field.push_back(fieldMs);
    total.push_back(opsMs + fieldMs);
  }
  // The same tube with the Fiedler field forced (the eigen solve the paper times; harmonic is the default).
  hairtubes::FieldParams fiedler;
  fiedler.mode = hairtubes::FieldMode::Fiedler;
  std::vector<double> eigenTotal;
  for (int k = 0; k < std::max(repeat, 1); ++k) {
    const auto t0 = Clock::now();
    const hairtubes::Operators operators = hairtubes::buildOperators(tube.mesh, 1.5);
    hairtubes::Result<hairtubes::TubeField> f = hairtubes::computeField(tube, topo, operators, fiedler);
    eigenTotal.push_back(msSince(t0));
  }
  return {{"vertices", tube.mesh.vertexCount()},
          {"faces", tube.mesh.faceCount()},
          {"field", source},
          {"cold", {{"operators", ops.front()}, {"field", field.front()}, {"total", total.front()}}},
          {"median", {{"operators", median(ops)}, {"field", median(field)}, {"total", median(total)}}},
          {"fiedlerTotal", {{"cold", eigenTotal.front()}, {"median", median(eigenTotal)}}}};
}

// Tube 0 of the groom alone through the pipeline (a fresh one per run): the figure the wasm bench can measure too,
// so native and wasm compare the same tube. Operators + field, from the stats' per-tube ms.
json benchFirstTube(const std::string& obj, const hairtubes::GroomParams& base, int repeat) {
  std::vector<double> total;
  for (int k = 0; k < std::max(repeat, 1); ++k) {
    hairtubes::Pipeline pipeline;
    checkOrDie(pipeline.loadMesh(obj, "obj"), "loadMesh");
    checkOrDie(pipeline.setParams(base), "setParams");
    pipeline.setActiveTubes({0});
    checkOrDie(pipeline.run(), "run");
    const json ms = json::parse(pipeline.statsJson())["tubes"][0]["ms"];
    total.push_back(ms["operators"].get<double>() + ms["field"].get<double>());
  }
  return {{"cold", total.front()}, {"median", median(total)}};
}

json runBench(const Options& o) {
  const bool fromFile = !o.groomFile.empty();
  const std::string obj = fromFile ? readFileOrDie(o.groomFile) : tubegen::toObj(tubegen::makeBenchmarkGroom(o.tubes));
  const hairtubes::GroomParams base = paramsOrDie(R"({"hairsPerTube":4000,"isolines":32})", hairtubes::GroomParams{});
  // From a file: groom its first N tubes (all of them by default).
  std::vector<int> active;
  auto activate = [&](hairtubes::Pipeline& p) {
    if (!fromFile || size_t(o.tubes) >= p.tubeCount()) return;
    if (active.empty()) for (int i = 0; i < o.tubes; ++i) active.push_back(i);
    p.setActiveTubes(active);
  };

  // Cold: a fresh pipeline each run, from OBJ bytes to strand buffers.
  std::vector<double> coldRuns;
  std::vector<json> coldStats;
  std::vector<double> checksumRuns;
  std::unique_ptr<hairtubes::Pipeline> warm;
  for (int k = 0; k < o.repeat; ++k) {
    auto pipeline = std::make_unique<hairtubes::Pipeline>();
    const auto start = Clock::now();
    checkOrDie(pipeline->loadMesh(obj, "obj"), "loadMesh");
    checkOrDie(pipeline->setParams(base), "setParams");
    activate(*pipeline);
    checkOrDie(pipeline->run(), "run");
    readPoints(*pipeline, true);
    coldRuns.push_back(msSince(start));
    const auto hashStart = Clock::now();
    const std::string stats = pipeline->statsJson();  // with the checksum: FNV-1a of the positions, timed apart
    checksumRuns.push_back(msSince(hashStart));
    coldStats.push_back(json::parse(stats));
    warm = std::move(pipeline);  // the last one is restyled below
  }
  const json& last = coldStats.back();
  size_t vertices = 0, faces = 0;  // of the groomed tubes
  for (const json& t : last["tubes"]) {
    vertices += t["vertices"].get<size_t>();
    faces += t["faces"].get<size_t>();
  }
  const hairtubes::StageCounters afterCold = warm->counters();

  const Restyle restyleA{"restyleA", R"({"hairsPerTube":3000})", R"({"hairsPerTube":4000})"};
  const Restyle restyleB{"restyleB", R"({"density":{"keys":[[0,0.3],[0.7,1],[1,1]],"interp":"smooth"}})",
                         R"({"density":{"keys":[[0,1],[1,1]],"interp":"linear"}})"};
  const json a = benchRestyle(*warm, restyleA, o.repeat);
  const json b = benchRestyle(*warm, restyleB, o.repeat);
  // One restyle per style control (docs/method.md §9–10), each from the unstyled groom and back.
  json styles = json::object();
  bool stylesUntouched = true;
  for (const Restyle& r : kStyleRestyles) {
    styles[r.name] = benchRestyle(*warm, r, o.repeat);
    stylesUntouched = stylesUntouched && styles[r.name]["noEigenResolve"].get<bool>();
  }

  json out;
  out["build"] = "native";
  out["repeat"] = o.repeat;
  out["groom"] = {{"tubes", last["totals"]["tubes"]},
                  {"file", fromFile ? json(o.groomFile) : json(nullptr)},
                  {"vertices", vertices},
                  {"faces", faces},
                  {"bytes", obj.size()},
                  {"hairsPerTube", 4000},
                  {"isolines", 32}};
  out["cold"] = {{"ms", median(coldRuns)},
                 {"runs", coldRuns},
                 {"stages", stageMedians(coldStats)},
                 {"perTube", perTube(last)},
                 {"counters", countersJson(afterCold)}};
  out["restyleA"] = a;
  out["restyleB"] = b;
  out["styleRestyles"] = styles;
  out["noEigenResolveOnRestyle"] = a["noEigenResolve"].get<bool>() && b["noEigenResolve"].get<bool>() && stylesUntouched;
  out["totals"] = {{"tubes", last["totals"]["tubes"]},
                   {"groomed", last["totals"]["groomed"]},
                   {"failed", last["totals"]["failed"]},
                   {"strands", last["totals"]["strands"]},
                   {"points", last["totals"]["points"]}};
  out["checksum"] = last["checksum"];
  out["checksumMs"] = median(checksumRuns);
  out["singleTube"] = benchSingleTube(o.repeat);
  out["firstTube"] = benchFirstTube(obj, base, o.repeat);
  out["peakRssMB"] = peakRssMB();  // before the memory pass, whose array is not the pipeline's
  size_t positionFloats = 0;
  for (size_t i = 0; i < warm->pointSpanCount(); ++i) positionFloats += warm->pointSpanPoints(i) * 3;
  warm.reset();
  out["memoryPass"] = memoryPass(positionFloats, 3);
  const double passMs = out["memoryPass"]["ms"].get<double>();
  out["memoryPassMs"] = passMs;
  annotate(out["cold"], passMs, last["totals"]["points"].get<double>());
  for (const char* name : {"restyleA", "restyleB"}) annotate(out[name], passMs, out[name]["points"].get<double>());
  for (auto it = out["styleRestyles"].begin(); it != out["styleRestyles"].end(); ++it)
    annotate(*it, passMs, (*it)["points"].get<double>());
  return out;
}

void printTable(const json& r) {
  auto ms = [](const json& v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%10.2f ms", v.get<double>());
    return std::string(buf);
  };
  const json& g = r["groom"];
  std::cout << "hairtubes_bench (native): " << g["tubes"] << " tubes, " << g["vertices"] << " vertices, "
            << g["hairsPerTube"] << " hairs/tube, " << g["isolines"] << " isolines; median of " << r["repeat"]
            << " run(s)\n";
  // "× pass": the figure as a multiple of one memory pass; ns/pt: per point of the groom.
  auto rel = [](const json& scenario, const char* stage = nullptr) {
    const json& x = stage ? scenario["stagesXMemoryPass"][stage] : scenario["xMemoryPass"];
    const json& ns = stage ? scenario["stagesNsPerPoint"].value(stage, json()) : scenario["nsPerPoint"];
    char buf[64];
    int n = std::snprintf(buf, sizeof buf, "  %7.2f x pass", x.is_number() ? x.get<double>() : 0.0);
    if (ns.is_number()) std::snprintf(buf + n, sizeof buf - size_t(n), "  %7.2f ns/pt", ns.get<double>());
    return std::string(buf);
  };
  std::printf("  memory pass (write %.0f MB of float32 once) %s\n", r["memoryPass"]["bytes"].get<double>() / 1e6,
              ms(r["memoryPassMs"]).c_str());
  std::cout << "  cold (bytes -> buffers) " << ms(r["cold"]["ms"]) << rel(r["cold"]) << "   (wasm target <= 1500 ms)\n";
  std::cout << "  checksum (the stats with FNV-1a of the positions, after the cold run) " << ms(r["checksumMs"]) << "\n";
  for (const char* name : kStageNames) {
    std::printf("    %-10s %s%s\n", name, ms(r["cold"]["stages"][name]).c_str(), rel(r["cold"], name).c_str());
  }
  std::cout << "  per tube (mean / median / max):\n";
  for (const char* name : {"operators", "field", "rings", "strands", "operatorsAndField", "parameterization"}) {
    const json& s = r["cold"]["perTube"][name];
    std::printf("    %-18s %8.3f / %8.3f / %8.3f ms%s\n", name, s["mean"].get<double>(), s["median"].get<double>(),
                s["max"].get<double>(), std::string(name) == "parameterization" ? "   (target <= 5 ms)" : "");
  }
  for (const char* name : {"restyleA", "restyleB"}) {
    const json& s = r[name];
    std::cout << "  " << name << " " << s["change"].dump() << " " << ms(s["ms"]) << rel(s) << "   (wasm target <= 100 ms)"
              << "  counters delta " << s["counterDelta"].dump() << "\n";
  }
  for (auto it = r["styleRestyles"].begin(); it != r["styleRestyles"].end(); ++it) {
    std::cout << "  style " << it.key() << " " << (*it)["change"].dump() << " " << ms((*it)["ms"]) << rel(*it)
              << "   (wasm target <= 100 ms)  counters delta " << (*it)["counterDelta"].dump() << "\n";
  }
  std::cout << "  no eigen re-solve on restyle: " << (r["noEigenResolveOnRestyle"].get<bool>() ? "yes" : "NO") << "\n";
  const json& st = r["singleTube"];
  std::cout << "  single tube " << st["vertices"] << " vertices (" << st["field"].get<std::string>()
            << "): operators + field cold " << ms(st["cold"]["total"]) << ", median " << ms(st["median"]["total"])
            << "   (target <= 5 ms); Fiedler forced median " << ms(st["fiedlerTotal"]["median"]) << "\n";
  std::cout << "  tube 0 of the groom alone: operators + field cold " << ms(r["firstTube"]["cold"]) << ", median "
            << ms(r["firstTube"]["median"]) << "\n";
  std::cout << "  totals: " << r["totals"].dump() << "  checksum " << r["checksum"].get<std::string>() << "\n";
  std::printf("  peak RSS %.1f MB\n", r["peakRssMB"].get<double>());
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parseOptions(argc, argv);
  if (!o.checksumFile.empty()) return checksumMode(o.checksumFile, o.styleFile, o.attributes);
  const json result = runBench(o);
  if (o.json) std::cout << result.dump() << "\n";
  else printTable(result);
  return 0;
}
