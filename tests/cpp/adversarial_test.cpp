// The adversarial corpus (issue 12; tests/fixtures/make_adversarial.cpp writes it to build/fixtures/adversarial),
// natively: every manifest case goes through the entry points the CLI uses (Pipeline loadMesh, parseParams +
// setParams for --style, run, statsJson), in a forked child, so a crash or an abort fails that case by name and
// the child's peak resident memory is measured by itself. The wasm CLI runs the same cases in
// tests/unit/adversarial.test.ts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hairtubes/params.h"
#include "hairtubes/pipeline.h"

using namespace hairtubes;
using nlohmann::json;

namespace {

const std::string kDir = std::string(HT_BUILD_FIXTURES_DIR) + "/adversarial";

// The stated seconds bound the child's CPU time (user + system: what the case takes on an idle core), with half
// to spare: CPU time too grows on a busy machine (shared caches and cores; tests/unit/adversarial.test.ts). Its wall time depends on what else the shared machine (2 cores, a lead and two helpers building
// and testing) runs: it may reach three times the stated seconds. Memory does not depend on the load: the bound
// holds with a quarter to spare for the allocator's slack.
constexpr double kCpuMargin = 1.5;
constexpr double kWallMargin = 3.0;
constexpr double kMemoryMargin = 1.25;

bool readFile(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return true;
}

std::vector<json> loadCases() {
  std::string text;
  if (!readFile(kDir + "/manifest.json", text)) return {};
  json m = json::parse(text, nullptr, false);
  if (m.is_discarded() || !m.contains("cases")) return {};
  return std::vector<json>(m["cases"].begin(), m["cases"].end());
}

// The CLI's format choice (cli/main.ts meshFormat): by extension, else sniffed.
std::string formatOf(const std::string& file) {
  const std::string ext = file.substr(file.rfind('.') == std::string::npos ? file.size() : file.rfind('.'));
  if (ext == ".obj") return "obj";
  if (ext == ".ply") return "ply";
  return "auto";
}

// The params text of a --style document as the CLI reads it (cli/main.ts readStyle): the app's exported style
// wraps them as {"format": "hairtubes-style", "params": {…}}; anything else goes to the core as it is.
Result<std::string> styleParams(const std::string& text) {
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || doc.value("format", json()) != "hairtubes-style")
    return Result<std::string>::success(text);
  if (!doc.contains("params") || !doc["params"].is_object())
    return Result<std::string>::failure(
        Status::error(StatusCode::InvalidArgument, "a hairtubes-style document needs a \"params\" object"));
  return Result<std::string>::success(doc["params"].dump());
}

json statusJson(const std::string& stage, const Status& s) {
  return {{"stage", stage}, {"code", toString(s.code)}, {"message", s.message}, {"tube", s.tube}};
}

// One case as the CLI's groom runs it; the outcome as JSON (what the parent asserts on).
json runCase(const json& c) {
  std::string bytes;
  if (!readFile(kDir + "/" + c["file"].get<std::string>(), bytes)) return {{"stage", "io"}, {"message", "cannot read"}};
  Pipeline p;
  if (Status s = p.loadMesh(bytes, formatOf(c["file"])); !s.ok()) return statusJson("load", s);
  if (c.contains("style")) {
    std::string style;
    if (!readFile(kDir + "/" + c["style"].get<std::string>(), style)) return {{"stage", "io"}, {"message", "no style"}};
    const Result<std::string> text = styleParams(style);
    if (!text.ok()) return statusJson("params", text.status);
    Result<GroomParams> params = parseParams(text.value, p.params());
    if (!params.ok()) return statusJson("params", params.status);
    if (Status s = p.setParams(params.value); !s.ok()) return statusJson("params", s);
  }
  if (Status s = p.run(); !s.ok()) return statusJson("groom", s);
  json out = {{"stage", "done"}, {"stats", json::parse(p.statsJson())}};
  // Strand roots (each strand's first point): their bounding-box diagonal.
  const StrandBuffers& b = p.buffers();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t s = 0; s + 1 < b.offsets.size(); ++s)
    for (int k = 0; k < 3; ++k) {
      const double x = b.positions[3 * size_t(b.offsets[s]) + k];
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  out["rootSpread"] = b.offsets.size() > 1 ? std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0.0;
  std::set<std::array<float, 3>> distinct;
  for (size_t s = 0; s + 1 < b.offsets.size(); ++s) {
    const float* p = &b.positions[3 * size_t(b.offsets[s])];
    distinct.insert({p[0], p[1], p[2]});
  }
  out["distinctRoots"] = distinct.size();
  return out;
}

struct Child {
  json outcome;
  std::string failure;  // non-empty: the child did not answer (a signal, an exit without a result)
  double seconds = 0, cpuSeconds = 0, peakMB = 0;
};

Child runForked(const json& c) {
  Child r;
  int fds[2];
  if (pipe(fds) != 0) {
    r.failure = "pipe failed";
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string text;
    try {
      text = runCase(c).dump(-1, ' ', false, json::error_handler_t::replace);
    } catch (const std::exception& e) {
      text = json{{"stage", "exception"}, {"message", e.what()}}.dump(-1, ' ', false, json::error_handler_t::replace);
    }
    for (size_t at = 0; at < text.size();) {
      const ssize_t n = write(fds[1], text.data() + at, text.size() - at);
      if (n <= 0) _exit(3);
      at += size_t(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[1 << 16];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peakMB = double(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
  r.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                 double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
  if (WIFSIGNALED(status)) {
    r.failure = std::string("the case crashed: signal ") + strsignal(WTERMSIG(status));
  } else if (WEXITSTATUS(status) != 0 || text.empty()) {
    r.failure = "the case exited " + std::to_string(WEXITSTATUS(status)) + " without an answer";
  } else {
    r.outcome = json::parse(text, nullptr, false);
    if (r.outcome.is_discarded()) r.failure = "unreadable answer: " + text.substr(0, 200);
  }
  return r;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A manifest record; printed by its name (gtest and ctest show it beside the test's name).
struct CorpusCase {
  json record;
};
void PrintTo(const CorpusCase& c, std::ostream* os) { *os << c.record.value("name", "?"); }

std::vector<CorpusCase> corpusCases() {
  std::vector<CorpusCase> out;
  for (json& c : loadCases()) out.push_back({std::move(c)});
  return out;
}

class Adversarial : public ::testing::TestWithParam<CorpusCase> {};

TEST_P(Adversarial, AnswersAsExpectedWithinItsBounds) {
  const json& c = GetParam().record;
  // HT_ADVERSARIAL_PENDING=1 runs the pending cases too (each should fail until its fix lands).
  const char* runPending = std::getenv("HT_ADVERSARIAL_PENDING");
  if (c.contains("pendingFix") && !(runPending && std::string(runPending) == "1"))
    GTEST_SKIP() << "pending: " << c["pendingFix"].get<std::string>();
  const Child r = runForked(c);
  ASSERT_TRUE(r.failure.empty()) << c["name"] << ": " << r.failure;
  const json& o = r.outcome;
  const json& expect = c["expect"];
  ASSERT_NE(o["stage"], "exception") << o["message"];
  ASSERT_NE(o["stage"], "io") << o["message"];
  // No case may end in an internal error, whatever it expects.
  EXPECT_NE(o.value("code", ""), "internal") << o["message"];
  if (expect.contains("error") && expect["stage"] != "tube") {
    ASSERT_EQ(o["stage"], expect["stage"]) << o.dump();
    EXPECT_EQ(o["code"], expect["error"]) << o["message"];
    EXPECT_TRUE(contains(o["message"], expect["message"])) << o["message"] << "\n  expected to contain "
                                                            << expect["message"];
  } else {
    ASSERT_EQ(o["stage"], std::string("done")) << o.dump();
    const json& stats = o["stats"];
    const json& tubes = stats["tubes"];
    for (const json& t : tubes) EXPECT_NE(t.value("status", ""), "internal") << t.value("message", "");
    if (expect.contains("error")) {  // every tube fails; the named one with this code and message
      EXPECT_EQ(stats["totals"]["groomed"], 0) << stats["totals"];
      const int id = expect["tube"];
      ASSERT_LT(size_t(id), tubes.size());
      EXPECT_EQ(tubes[size_t(id)]["status"], expect["error"]) << tubes[size_t(id)].value("message", "");
      EXPECT_TRUE(contains(tubes[size_t(id)].value("message", ""), expect["message"]))
          << tubes[size_t(id)].value("message", "") << "\n  expected to contain " << expect["message"];
    } else {
      const json& h = expect["hair"];
      EXPECT_GE(stats["totals"]["strands"].get<int64_t>(), h["minStrands"].get<int64_t>());
      EXPECT_EQ(stats["totals"]["tubes"], h["tubes"]);
      EXPECT_EQ(stats["totals"]["groomed"], h["groomed"]);
      for (const json& f : h.value("failedTubes", json::array())) {
        const size_t id = f["tube"];
        ASSERT_LT(id, tubes.size());
        EXPECT_EQ(tubes[id]["status"], f["code"]);
        EXPECT_TRUE(contains(tubes[id].value("message", ""), f["message"])) << tubes[id].value("message", "");
      }
      if (h.contains("warning")) {
        bool found = false;
        for (const json& t : tubes)
          for (const json& w : t["warnings"]) found = found || contains(w, h["warning"]);
        EXPECT_TRUE(found) << "no tube warns " << h["warning"];
      }
      if (h.contains("meshWarning")) {
        bool found = false;
        for (const json& w : stats["warnings"]) found = found || contains(w, h["meshWarning"]);
        EXPECT_TRUE(found) << "the mesh does not warn " << h["meshWarning"] << "; its warnings: " << stats["warnings"];
      }
      if (h.contains("rootSpread")) {
        const json& s = h["rootSpread"];
        // Buffers are in the groom frame where the stats name one (world = origin + scale · frame, issue 12 item 3).
        const json frame = stats.value("frame", json::object());
        const double scale = frame.is_object() ? frame.value("scale", 1.0) : 1.0;
        const double fraction = o["rootSpread"].get<double>() * scale / s["diameter"].get<double>();
        EXPECT_GE(fraction, s["minFraction"].get<double>()) << "strand roots collapsed";
        EXPECT_LE(fraction, s["maxFraction"].get<double>()) << "strand roots scattered";
        EXPECT_GE(o["distinctRoots"].get<double>(), s["minDistinctFraction"].get<double>() * stats["totals"]["strands"].get<double>())
            << "hairs share roots (float32 rounding)";
      }
    }
  }
  EXPECT_LT(r.cpuSeconds, kCpuMargin * c["seconds"].get<double>()) << "CPU; stated " << c["seconds"] << " s";
  EXPECT_LT(r.seconds, kWallMargin * c["seconds"].get<double>()) << "wall; stated " << c["seconds"] << " s";
  EXPECT_LT(r.peakMB, kMemoryMargin * c["memoryMB"].get<double>()) << "stated " << c["memoryMB"] << " MB";
  RecordProperty("seconds", std::to_string(r.seconds));
  RecordProperty("cpuSeconds", std::to_string(r.cpuSeconds));
  RecordProperty("peakMB", std::to_string(r.peakMB));
  std::printf("[ corpus   ] %s: %.2f s CPU, %.2f s wall, %.0f MB\n", c["name"].get<std::string>().c_str(), r.cpuSeconds,
              r.seconds, r.peakMB);
}

std::string caseName(const ::testing::TestParamInfo<CorpusCase>& info) {
  std::string name = info.param.record["name"];
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, Adversarial, ::testing::ValuesIn(corpusCases()), caseName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Adversarial);

// The corpus exists, is large enough, and names every case uniquely with a reason and bounds.
TEST(AdversarialCorpus, ManifestHasAtLeastFiftyDescribedCases) {
  const std::vector<json> cases = loadCases();
  ASSERT_GE(cases.size(), 50u) << "run build/native/make_adversarial build/fixtures/adversarial (scripts/setup.sh)";
  std::vector<std::string> names;
  for (const json& c : cases) {
    names.push_back(c["name"]);
    EXPECT_FALSE(c["why"].get<std::string>().empty()) << c["name"];
    EXPECT_LE(c["seconds"].get<double>(), 5.0) << c["name"];
    EXPECT_GT(c["memoryMB"].get<double>(), 0.0) << c["name"];
    EXPECT_TRUE(c["expect"].contains("hair") || c["expect"].contains("error")) << c["name"];
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "duplicate case names";
}

}  // namespace
