// The parameter table (params.h) and everything derived from it: the strict parser, the validator, the
// serialiser, the stage keys and the schema JSON. A key's name, range, stage and description are written here
// and nowhere else; its default is the struct member's initializer, read through the entry's getter.
#include "hairtubes/params.h"

#include "hairtubes/quote.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <type_traits>

namespace hairtubes {

using nlohmann::json;

namespace {

// One row of the table: the spec, and how to read and write the value in GroomParams. `set` receives a value
// already checked against the spec (for a ramp: a possibly partial object, merged over the current ramp).
struct Entry {
  ParamSpec spec;
  json (*get)(const GroomParams&);
  void (*set)(GroomParams&, const json&);
};

constexpr double kMaxSeed = 9007199254740991.0;  // 2^53 − 1
constexpr double kMaxTubeId = 1073741824.0;      // 2^30

json rampToJson(const Ramp& r) {
  json keys = json::array();
  for (const auto& k : r.keys) keys.push_back({k.first, k.second});
  return {{"keys", keys}, {"interp", r.interp == Ramp::Interp::Smooth ? "smooth" : "linear"}};
}

void mergeRamp(Ramp& ramp, const json& v) {
  if (v.contains("keys")) {
    ramp.keys.clear();
    for (const json& k : v["keys"]) ramp.keys.emplace_back(k[0].get<double>(), k[1].get<double>());
  }
  if (v.contains("interp")) ramp.interp = v["interp"] == "smooth" ? Ramp::Interp::Smooth : Ramp::Interp::Linear;
}

template <class T>
void setNumber(T& out, const json& v) {
  out = static_cast<T>(v.get<double>());  // integers are checked integral; seeds ≤ 2^53 are exact in a double
}

ParamSpec spec(std::string key, ParamType type, ParamStage stage, std::string description) {
  ParamSpec s;
  s.key = std::move(key);
  s.type = type;
  s.stage = stage;
  s.description = std::move(description);
  return s;
}
ParamSpec nonZero(ParamSpec s) {
  s.nonZero = true;
  return s;
}

ParamSpec ranged(std::string key, ParamType type, double lo, double hi, ParamStage stage, std::string description) {
  ParamSpec s = spec(std::move(key), type, stage, std::move(description));
  s.min = lo;
  s.max = hi;
  return s;
}
ParamSpec choice(std::string key, std::vector<std::string> options, ParamStage stage, std::string description) {
  ParamSpec s = spec(std::move(key), ParamType::Enum, stage, std::move(description));
  s.options = std::move(options);
  return s;
}
ParamSpec listed(std::string key, ParamType type, size_t maxItems, ParamStage stage, std::string description) {
  ParamSpec s = spec(std::move(key), type, stage, std::move(description));
  s.maxItems = maxItems;
  return s;
}

// Accessors for a plain member: number, integer or boolean.
#define HT_NUMBER(member)                                                 \
  [](const GroomParams& p) -> json { return p.member; },                  \
  [](GroomParams& p, const json& v) { setNumber(p.member, v); }
#define HT_BOOL(member)                                                   \
  [](const GroomParams& p) -> json { return p.member; },                  \
  [](GroomParams& p, const json& v) { p.member = v.get<bool>(); }
#define HT_RAMP(member)                                                   \
  [](const GroomParams& p) -> json { return rampToJson(p.member); },      \
  [](GroomParams& p, const json& v) { mergeRamp(p.member, v); }

using S = ParamStage;
using T = ParamType;

const std::vector<Entry>& table() {
  static const std::vector<Entry> entries = {
      // --- operators and field (an eigen solve per tube) ---
      {ranged("lambda", T::Number, 0, 100, S::Operators,
              "Stabilisation λ of the polygon Laplace–Beltrami operator (higher: stiffer on non-planar polygons)."),
       HT_NUMBER(field.lambda)},
      {choice("field", {"auto", "harmonic", "fiedler"}, S::Field,
              "The field along each tube (auto): harmonic between two open ends, else the best Fiedler "
              "eigenvector; a card none serves gets the harmonic root-to-tip-edge field, a ring the periodic one."),
       [](const GroomParams& p) -> json { return toString(p.field.mode); },
       [](GroomParams& p, const json& v) {
         p.field.mode = v == "harmonic" ? FieldMode::Harmonic : v == "fiedler" ? FieldMode::Fiedler : FieldMode::Auto;
       }},
      {ranged("nev", T::Integer, 2, 10, S::Field,
              "Eigenpairs computed per tube; the field is chosen among eigenvectors x1 … x(nev−1)."),
       HT_NUMBER(field.nev)},
      // --- rings ---
      {ranged("isolines", T::IntegerOrAuto, 3, 512, S::Rings,
              "Isolines per tube N, each one ring (both end rings included); \"auto\" derives N from the tube's length and girth."),
       [](const GroomParams& p) -> json { return p.rings.autoIsolines ? json("auto") : json(p.rings.isolines); },
       [](GroomParams& p, const json& v) {
         p.rings.autoIsolines = v == "auto";
         if (!p.rings.autoIsolines) setNumber(p.rings.isolines, v);
       }},
      {choice("spacing", {"arclength", "isovalue"}, S::Rings,
              "Ring placement: even steps along the medial path (arclength) or even field values (isovalue, "
              "the paper's)."),
       [](const GroomParams& p) -> json { return toString(p.rings.spacing); },
       [](GroomParams& p, const json& v) { p.rings.spacing = v == "isovalue" ? Spacing::Isovalue : Spacing::Arclength; }},
      {ranged("pointsPerRing", T::Integer, 4, 256, S::Rings,
              "Points per ring n: the outer strands of each tube."),
       HT_NUMBER(rings.pointsPerRing)},
      {ranged("denseValues", T::Integer, 16, 1024, S::Rings,
              "Arclength spacing: field values traced to measure the medial path."),
       HT_NUMBER(rings.denseValues)},
      {ranged("maxTurnDegrees", T::Number, 1, 90, S::Rings,
              "Auto isolines: the most the medial axis may turn between two rings, in degrees."),
       HT_NUMBER(rings.maxTurnDegrees)},
      // --- strands ---
      {ranged("hairsPerTube", T::Integer, 1, 200000, S::Strands,
              "Strands per tube, outer and inner (outer = pointsPerRing)."),
       HT_NUMBER(strands.hairsPerTube)},
      {ranged("smoothing.iterations", T::Integer, 0, 100, S::Strands,
              "Laplacian smoothing passes along each outer strand (root and tip fixed)."),
       HT_NUMBER(strands.smoothingIterations)},
      {ranged("smoothing.strength", T::Number, 0, 1, S::Strands, "Step of each smoothing pass."),
       HT_NUMBER(strands.smoothingStrength)},
      {spec("project", T::Boolean, S::Strands, "Project smoothed outer strands back onto the tube's surface."),
       HT_BOOL(strands.project)},
      {nonZero(spec("density", T::Ramp, S::Strands,
                    "Inner strand density over the radius r (0 = medial axis, 1 = surface).")),
       HT_RAMP(strands.density)},
      {ranged("jitter", T::Number, 0, 1, S::Strands,
              "Random offset of inner roots: 0 = the pure low-discrepancy pattern, 1 = a whole cell."),
       HT_NUMBER(strands.jitter)},
      {ranged("seed", T::Integer, 0, kMaxSeed, S::Strands, "Seed of the inner-strand pattern, jitter and style noise."),
       HT_NUMBER(strands.seed)},
      {ranged("upsample", T::Integer, 1, 8, S::Strands,
              "Points per ring interval along each strand (Catmull–Rom between rings)."),
       HT_NUMBER(strands.upsample)},
      {ranged("rootWidth", T::Number, 1e-9, 1e6, S::Strands, "Strand width at the root, in mesh units."),
       HT_NUMBER(strands.rootWidth)},
      {spec("taper", T::Ramp, S::Strands, "Width multiplier along the strand, over t (0 = root, 1 = tip)."),
       HT_RAMP(strands.taper)},
      // --- style (while the buffers are assembled) ---
      {ranged("clump.count", T::Integer, 0, 1024, S::Style, "Clumps per tube (per fracture cell); 0 = off."),
       HT_NUMBER(style.clump.count)},
      {ranged("clump.strength", T::Number, 0, 1, S::Style,
              "Pull toward the clump's mean curve at profile 1 (1 = onto it)."),
       HT_NUMBER(style.clump.strength)},
      {spec("clump.profile", T::Ramp, S::Style, "Clump strength multiplier over t."), HT_RAMP(style.clump.profile)},
      {ranged("frizz.amplitude", T::Number, 0, 4, S::Style, "Frizz (scraggle) amplitude, × the local radius; 0 = off."),
       HT_NUMBER(style.frizz.amplitude)},
      {ranged("frizz.frequency", T::Number, 0, 64, S::Style, "Frizz periods per strand."),
       HT_NUMBER(style.frizz.frequency)},
      {spec("frizz.profile", T::Ramp, S::Style, "Frizz amplitude multiplier over t."), HT_RAMP(style.frizz.profile)},
      {ranged("strays.percent", T::Number, 0, 100, S::Style,
              "Stray strands, % of each tube's strands (exactly round(percent/100 · S)); 0 = off."),
       HT_NUMBER(style.strays.percent)},
      {spec("strays.distribution", T::Ramp, S::Style, "How likely a strand is to stray, over its radius r."),
       HT_RAMP(style.strays.distribution)},
      {ranged("strays.amount", T::Number, 0, 20, S::Style, "How far a stray leaves the axis at its tip, × local radius."),
       HT_NUMBER(style.strays.amount)},
      {ranged("strays.noise", T::Number, 0, 1, S::Style, "Wobble of a stray: 0 = a smooth arc, 1 = as much as its push."),
       HT_NUMBER(style.strays.noise)},
      {ranged("strays.length", T::Number, -0.9, 3, S::Style, "Length change of each stray: × (1 + length·u), u ∈ [0, 1)."),
       HT_NUMBER(style.strays.length)},
      // --- voronoi fracture (sub-tubes before strands) ---
      {spec("fracture.enabled", T::Boolean, S::Fracture, "Split each tube into voronoi sub-tubes."),
       HT_BOOL(fracture.enabled)},
      {ranged("fracture.cells", T::Integer, 1, 256, S::Fracture, "Cells K per tube."), HT_NUMBER(fracture.cells)},
      {[] {
         ParamSpec s = listed("fracture.tubeCells", T::TubeCells, 4096, S::Fracture,
                              "Per-tube cell counts [tube id, K] overriding fracture.cells.");
         s.min = 1;
         s.max = 256;
         return s;
       }(),
       [](const GroomParams& p) -> json {
         json out = json::array();
         for (const auto& [id, k] : p.fracture.tubeCells) out.push_back({id, k});
         return out;
       },
       [](GroomParams& p, const json& v) {
         std::map<int, int> cells;  // sorted by id; a repeated id keeps its last count
         for (const json& e : v) cells[int(e[0].get<double>())] = int(e[1].get<double>());
         p.fracture.tubeCells.assign(cells.begin(), cells.end());
       }},
      {ranged("fracture.seed", T::Integer, 0, kMaxSeed, S::Fracture, "Seed of the random cell sites."),
       HT_NUMBER(fracture.seed)},
      {listed("fracture.sites", T::Sites, 256, S::Fracture,
              "User cell sites [x, y] in the unit disc of the cross-section; empty = seeded random sites."),
       [](const GroomParams& p) -> json {
         json out = json::array();
         for (const Vec2& q : p.fracture.sites) out.push_back({q.x(), q.y()});
         return out;
       },
       [](GroomParams& p, const json& v) {
         p.fracture.sites.clear();
         for (const json& e : v) p.fracture.sites.emplace_back(e[0].get<double>(), e[1].get<double>());
       }},
      {ranged("fracture.section", T::Number, 0, 1, S::Fracture,
              "The cross-section that defines the pattern: 0 = root ring, 1 = tip ring."),
       HT_NUMBER(fracture.section)},
      {ranged("fracture.separation", T::Number, 0, 0.95, S::Fracture,
              "Sub-tubes shrink about their own centroid by separation·t."),
       HT_NUMBER(fracture.separation)},
      {ranged("fracture.taper", T::Number, 0, 1, S::Fracture, "And toward their tip by taper·t² (1 = to a point)."),
       HT_NUMBER(fracture.taper)},
      // --- debug layers and root orientation ---
      {spec("geodesic", T::Boolean, S::Debug,
            "Also compute the heat-method distance from each tube's root (a debug layer; never changes strands)."),
       HT_BOOL(geodesic)},
      {spec("flipAll", T::Boolean, S::Orientation, "Reverse every tube's automatic root choice."), HT_BOOL(flipAll)},
      {listed("flip", T::TubeIds, 65536, S::Orientation, "Tube ids whose root choice is reversed (after flipAll)."),
       [](const GroomParams& p) -> json { return std::vector<int>(p.flipTubes.begin(), p.flipTubes.end()); },
       [](GroomParams& p, const json& v) {
         p.flipTubes.clear();
         for (const json& id : v) p.flipTubes.insert(int(id.get<double>()));
       }},
      // --- limits, checked before anything big is allocated ---
      {ranged("limits.strandMemory", T::Number, 0.001, 1024, S::Limits,
              "The most memory one groom's strands may take, in GB (10⁹ bytes): a groom needing more is refused "
              "before it is built, with the numbers (wasm's heap ends at 2 GB)."),
       HT_NUMBER(limits.strandMemoryGB)},
      {ranged("limits.tubeVertices", T::Integer, 3, 2147483647, S::Limits,
              "The most vertices one tube (piece) may have: a bigger one gets a resource-limit error instead of "
              "a field solve of minutes."),
       HT_NUMBER(limits.tubeVertices)},
  };
  return entries;
}

#undef HT_NUMBER
#undef HT_BOOL
#undef HT_RAMP

// --- checking a JSON value against a spec ----------------------------------------------------------------------

Status bad(const std::string& key, const std::string& why) {
  return Status::error(StatusCode::InvalidArgument, "parameter \"" + key + "\": " + why);
}

// As JavaScript prints it: integral values without ".0" (the app's messages and the core's must read alike).
std::string numberText(double x) {
  if (std::floor(x) == x && std::fabs(x) <= 9007199254740991.0) return std::to_string(static_cast<long long>(x));
  std::string text = json(x).dump();  // shortest round trip, exponent as "e-09": JavaScript writes "e-9"
  const size_t e = text.find('e');
  if (e != std::string::npos) {
    size_t digits = e + 2;
    while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
  }
  return text;
}

bool isIntegral(const json& v) {
  if (v.is_number_integer()) return true;
  if (!v.is_number_float()) return false;
  const double x = v.get<double>();
  return std::isfinite(x) && std::floor(x) == x;
}

Status checkNumber(const json& v, const std::string& key, double lo, double hi) {
  if (!v.is_number()) return bad(key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) return bad(key, "must be between " + numberText(lo) + " and " + numberText(hi));
  return Status::success();
}

Status checkInteger(const json& v, const std::string& key, double lo, double hi) {
  const std::string range = "must be an integer from " + numberText(lo) + " to " + numberText(hi);
  if (!v.is_number()) return bad(key, "expected an integer");
  if (!isIntegral(v)) return bad(key, range);
  const double x = v.get<double>();
  if (x < lo || x > hi) return bad(key, range);
  return Status::success();
}

Status checkRamp(const json& v, const std::string& key, bool nonZero) {
  if (!v.is_object()) return bad(key, R"(expected {"keys": [[x, y], ...], "interp": "linear"|"smooth"})");
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (it.key() == "keys") {
      if (!it->is_array() || it->empty() || it->size() > 64) return bad(key + ".keys", "expected 1 to 64 [x, y] pairs");
      bool above = false;
      for (const json& k : *it) {
        if (!k.is_array() || k.size() != 2 || !k[0].is_number() || !k[1].is_number()) {
          return bad(key + ".keys", "each key is [x, y] with numbers");
        }
        const double x = k[0].get<double>(), y = k[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || x > 1 || y < 0 || y > 1e6) {
          return bad(key + ".keys", "x must be in [0, 1] and y in [0, 1e6]");
        }
        above = above || y > 0;
      }
      if (nonZero && !above) return bad(key + ".keys", "are zero everywhere: some y must be above 0");
    } else if (it.key() == "interp") {
      if (*it != "linear" && *it != "smooth") return bad(key + ".interp", R"(expected "linear" or "smooth")");
    } else {
      return bad(key + "." + it.key(), "unknown key");
    }
  }
  return Status::success();
}

Status checkList(const json& v, const ParamSpec& s, const std::string& what) {
  if (!v.is_array() || v.size() > s.maxItems) {
    return bad(s.key, "expected a list of at most " + std::to_string(s.maxItems) + " " + what);
  }
  return Status::success();
}

Status checkValue(const ParamSpec& s, const json& v) {
  switch (s.type) {
    case ParamType::Number: return checkNumber(v, s.key, s.min, s.max);
    case ParamType::Integer: return checkInteger(v, s.key, s.min, s.max);
    case ParamType::IntegerOrAuto:
      if (v == "auto") return Status::success();
      if (!v.is_number()) return bad(s.key, "expected \"auto\" or an integer");
      return checkInteger(v, s.key, s.min, s.max);
    case ParamType::Boolean:
      return v.is_boolean() ? Status::success() : bad(s.key, "expected true or false");
    case ParamType::Enum:
      for (const std::string& o : s.options) {
        if (v == o) return Status::success();
      }
      {
        std::string list;
        for (size_t i = 0; i < s.options.size(); ++i) {
          list += (i == 0 ? "" : i + 1 == s.options.size() ? " or " : ", ") + ("\"" + s.options[i] + "\"");
        }
        return bad(s.key, "expected " + list);
      }
    case ParamType::Ramp: return checkRamp(v, s.key, s.nonZero);
    case ParamType::TubeIds: {
      Status st = checkList(v, s, "tube ids");
      for (size_t i = 0; st.ok() && i < v.size(); ++i) st = checkInteger(v[i], s.key + "[" + std::to_string(i) + "]", 0, kMaxTubeId);
      return st;
    }
    case ParamType::TubeCells: {
      Status st = checkList(v, s, "[tube id, cells] entries");
      for (size_t i = 0; st.ok() && i < v.size(); ++i) {
        const std::string at = s.key + "[" + std::to_string(i) + "]";
        if (!v[i].is_array() || v[i].size() != 2) return bad(at, "each entry is [tube id, cells]");
        st = checkInteger(v[i][0], at + "[0]", 0, kMaxTubeId);
        if (st.ok()) st = checkInteger(v[i][1], at + "[1]", s.min, s.max);
      }
      return st;
    }
    case ParamType::Sites: {
      Status st = checkList(v, s, "[x, y] sites");
      for (size_t i = 0; st.ok() && i < v.size(); ++i) {
        const std::string at = s.key + "[" + std::to_string(i) + "]";
        const json& e = v[i];
        if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number()) {
          return bad(at, "each site is [x, y] with numbers");
        }
        const double x = e[0].get<double>(), y = e[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || x * x + y * y > 1.0 + 1e-9) {
          return bad(at, "sites lie in the unit disc (x² + y² ≤ 1)");
        }
      }
      return st;
    }
  }
  return bad(s.key, "unsupported type");
}

const Entry* findEntry(std::string_view key) {
  for (const Entry& e : table()) {
    if (e.spec.key == key) return &e;
  }
  return nullptr;
}

// "smoothing", "clump", …: the first segments of dotted keys (a nested object in the JSON).
bool isGroup(std::string_view name) {
  for (const Entry& e : table()) {
    const std::string& k = e.spec.key;
    if (k.size() > name.size() && k.compare(0, name.size(), name) == 0 && k[name.size()] == '.') return true;
  }
  return false;
}

Status applyLeaf(GroomParams& p, const Entry& e, const json& v) {
  Status s = checkValue(e.spec, v);
  if (!s.ok()) return s;
  e.set(p, v);
  return Status::success();
}

// Insert `value` at the dotted `key` of `out` ("frizz.amplitude" → out["frizz"]["amplitude"]).
void putPath(json& out, const std::string& key, json value) {
  const size_t dot = key.find('.');
  if (dot == std::string::npos) out[key] = std::move(value);
  else out[key.substr(0, dot)][key.substr(dot + 1)] = std::move(value);
}

}  // namespace

const std::vector<ParamSpec>& paramSchema() {
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> out;
    for (const Entry& e : table()) out.push_back(e.spec);
    return out;
  }();
  return specs;
}

const ParamSpec* findParam(std::string_view key) {
  const Entry* e = findEntry(key);
  return e ? &e->spec : nullptr;
}

// The deepest nesting of arrays and objects in JSON text (strings skipped), counted up to `stop`.
static int jsonNesting(std::string_view text, int stop) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size() && deepest <= stop; ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\') ++i;
      else if (c == '"') inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// The first number token in `text` (after ':', '[' or ',') that no double holds, or text.size().
static size_t firstOverflowingNumber(std::string_view text) {
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!(c == '-' || (c >= '0' && c <= '9'))) continue;
    const size_t before = text.find_last_not_of(" \t\r\n", i == 0 ? 0 : i - 1);
    if (i == 0 || before == std::string_view::npos || std::string_view(":[,").find(text[before]) == std::string_view::npos)
      continue;
    const size_t end = std::min(text.size(), text.find_first_not_of("0123456789+-.eE", i));
    const std::string token(text.substr(i, end - i));
    if (!std::isfinite(std::strtod(token.c_str(), nullptr))) return i;
    i = end;
  }
  return text.size();
}

// Where the parser stopped, and the key whose value it was reading (1e999 is JSON no double holds).
static std::string invalidJsonMessage(std::string_view text) {
  size_t at = text.size();
  bool overflow = false;
  try {
    const json parsed = json::parse(text.begin(), text.end());  // only its exception is wanted (GCC ignores a (void))
    (void)parsed;
  } catch (const json::parse_error& e) {
    at = std::min(text.size(), e.byte > 0 ? size_t(e.byte - 1) : size_t(0));
  } catch (const json::out_of_range&) {  // "number overflow", without a position
    overflow = true;
    at = firstOverflowingNumber(text);
  } catch (...) {
  }
  // Back from the error to the nearest `"key" :`: the value being read belongs to it.
  const size_t colon = text.rfind(':', at);
  std::string key;
  if (colon != std::string_view::npos && colon > 0) {
    const size_t close = text.find_last_not_of(" \t\r\n", colon - 1);
    if (close != std::string_view::npos && close > 0 && text[close] == '"') {
      const size_t open = text.rfind('"', close - 1);
      if (open != std::string_view::npos) key = std::string(text.substr(open + 1, close - open - 1));
    }
  }
  const std::string where = " (at byte " + std::to_string(at) + ")";
  const std::string what = overflow ? "the number is out of range" : "not valid JSON";
  if (key.empty()) return overflow ? "parameters are not valid JSON: a number is out of range" + where
                                   : "parameters are not valid JSON" + where;
  return "parameter \"" + quoteInput(key) + "\": " + what + where;
}

Result<GroomParams> parseParams(std::string_view text, const GroomParams& base) {
  // Checked before parsing: every later walk of the document may then recurse (a params document is 4 deep).
  if (jsonNesting(text, kMaxParamsDepth) > kMaxParamsDepth) {
    return Result<GroomParams>::failure(Status::error(
        StatusCode::InvalidArgument,
        "parameters nest deeper than " + std::to_string(kMaxParamsDepth) + " levels of arrays and objects"));
  }
  json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Result<GroomParams>::failure(Status::error(StatusCode::InvalidArgument, invalidJsonMessage(text)));
  if (!doc.is_object()) {
    return Result<GroomParams>::failure(Status::error(StatusCode::InvalidArgument, "parameters must be a JSON object"));
  }
  GroomParams p = base;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    Status s;
    if (const Entry* e = findEntry(it.key())) {
      s = applyLeaf(p, *e, *it);
    } else if (isGroup(it.key())) {
      if (!it->is_object()) {
        s = bad(it.key(), "expected an object");
      } else {
        for (auto sub = it->begin(); s.ok() && sub != it->end(); ++sub) {
          const std::string key = it.key() + "." + sub.key();
          const Entry* e = findEntry(key);
          s = e ? applyLeaf(p, *e, *sub) : bad(key, "unknown key");
        }
      }
    } else {
      s = bad(it.key(), "unknown parameter");
    }
    if (!s.ok()) return Result<GroomParams>::failure(s);
  }
  return Result<GroomParams>::success(std::move(p));
}

Status validateParams(const GroomParams& p) {
  for (const Entry& e : table()) {
    Status s = checkValue(e.spec, e.get(p));
    if (!s.ok()) return s;
  }
  return Status::success();
}

std::string paramsToJson(const GroomParams& p) {
  json out = json::object();
  for (const Entry& e : table()) putPath(out, e.spec.key, e.get(p));
  return out.dump();
}

std::string stageKey(const GroomParams& p, ParamStage stage) {
  json values = json::array();
  for (const Entry& e : table()) {
    if (e.spec.stage == stage) values.push_back(e.get(p));
  }
  return values.dump();
}

std::string paramSchemaJson() {
  const GroomParams defaults;
  json params = json::array();
  for (const Entry& e : table()) {
    const ParamSpec& s = e.spec;
    json j = {{"key", s.key}, {"type", toString(s.type)}, {"default", e.get(defaults)},
              {"stage", toString(s.stage)}, {"description", s.description}};
    if (s.type == ParamType::Number || s.type == ParamType::Integer || s.type == ParamType::IntegerOrAuto ||
        s.type == ParamType::TubeCells) {
      j["min"] = s.min;
      j["max"] = s.max;
    }
    if (s.type == ParamType::Enum) j["options"] = s.options;
    if (s.maxItems) j["maxItems"] = s.maxItems;
    if (s.nonZero) j["nonZero"] = true;
    params.push_back(std::move(j));
  }
  return json{{"params", params}}.dump();
}

const char* toString(ParamType type) {
  switch (type) {
    case ParamType::Number: return "number";
    case ParamType::Integer: return "integer";
    case ParamType::IntegerOrAuto: return "integerOrAuto";
    case ParamType::Boolean: return "boolean";
    case ParamType::Enum: return "enum";
    case ParamType::Ramp: return "ramp";
    case ParamType::TubeIds: return "tubeIds";
    case ParamType::TubeCells: return "tubeCells";
    case ParamType::Sites: return "sites";
  }
  return "unknown";
}

const char* toString(ParamStage stage) {
  switch (stage) {
    case ParamStage::Operators: return "operators";
    case ParamStage::Field: return "field";
    case ParamStage::Rings: return "rings";
    case ParamStage::Orientation: return "orientation";
    case ParamStage::Strands: return "strands";
    case ParamStage::Fracture: return "fracture";
    case ParamStage::Style: return "style";
    case ParamStage::Debug: return "debug";
    case ParamStage::Limits: return "limits";
  }
  return "unknown";
}

}  // namespace hairtubes
