// The params JSON <-> GroomParams (schema in the README, "Parameters"). Strict: unknown keys and values out
// of range are errors naming the key, so a typo in a style file or a link never passes silently.
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <map>

#include "hairtubes/pipeline.h"

namespace hairtubes {

using nlohmann::json;

namespace {

Status bad(const std::string& key, const std::string& why) {
  return Status::error(StatusCode::InvalidArgument, "parameter \"" + key + "\": " + why);
}

Status readNumber(const json& v, const std::string& key, double lo, double hi, double& out) {
  if (!v.is_number()) return bad(key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    return bad(key, "must be between " + json(lo).dump() + " and " + json(hi).dump());
  }
  out = x;
  return Status::success();
}

Status readInt(const json& v, const std::string& key, long long lo, long long hi, int& out) {
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>())) {
    return bad(key, "expected an integer");
  }
  const double x = v.get<double>();
  if (x < double(lo) || x > double(hi)) {
    return bad(key, "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  }
  out = int(x);
  return Status::success();
}

Status readBool(const json& v, const std::string& key, bool& out) {
  if (!v.is_boolean()) return bad(key, "expected true or false");
  out = v.get<bool>();
  return Status::success();
}

Status readRamp(const json& v, const std::string& key, Ramp& out) {
  if (!v.is_object()) return bad(key, "expected {\"keys\": [[x, y], ...], \"interp\": \"linear\"|\"smooth\"}");
  Ramp ramp = out;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (it.key() == "keys") {
      if (!it->is_array() || it->size() < 1 || it->size() > 64) return bad(key + ".keys", "expected 1 to 64 [x, y] pairs");
      ramp.keys.clear();
      for (const json& k : *it) {
        if (!k.is_array() || k.size() != 2 || !k[0].is_number() || !k[1].is_number()) {
          return bad(key + ".keys", "each key is [x, y] with numbers");
        }
        const double x = k[0].get<double>(), y = k[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || x > 1 || y < 0 || y > 1e6) {
          return bad(key + ".keys", "x must be in [0, 1] and y ≥ 0");
        }
        ramp.keys.emplace_back(x, y);
      }
    } else if (it.key() == "interp") {
      if (*it == "linear") ramp.interp = Ramp::Interp::Linear;
      else if (*it == "smooth") ramp.interp = Ramp::Interp::Smooth;
      else return bad(key + ".interp", "expected \"linear\" or \"smooth\"");
    } else {
      return bad(key + "." + it.key(), "unknown key");
    }
  }
  out = ramp;
  return Status::success();
}

using FieldSetter = std::function<Status(const json&)>;

// A nested object whose keys are applied one by one over the current values (like the top level).
Status readObject(const json& v, const std::string& key, const std::map<std::string, FieldSetter>& fields) {
  if (!v.is_object()) return bad(key, "expected an object");
  for (auto it = v.begin(); it != v.end(); ++it) {
    auto f = fields.find(it.key());
    if (f == fields.end()) return bad(key + "." + it.key(), "unknown key");
    Status s = f->second(*it);
    if (!s.ok()) return s;
  }
  return Status::success();
}

// Seeds are integers in [0, 2^53 − 1]: every one survives a round trip through a JavaScript number (links).
Status readSeed(const json& v, const std::string& key, uint64_t& out) {
  constexpr uint64_t kMaxSafe = (uint64_t(1) << 53) - 1;
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) {
    return bad(key, "expected a non-negative integer");
  }
  const uint64_t x = v.get<uint64_t>();
  if (x > kMaxSafe) return bad(key, "must be at most 2^53 - 1");
  out = x;
  return Status::success();
}

Status readTubeCells(const json& v, std::vector<std::pair<int, int>>& out) {
  const std::string key = "fracture.tubeCells";
  if (!v.is_array() || v.size() > 4096) return bad(key, "expected up to 4096 [tube id, cells] pairs");
  std::map<int, int> cells;
  for (const json& e : v) {
    if (!e.is_array() || e.size() != 2) return bad(key, "each entry is [tube id, cells]");
    int id = 0, k = 0;
    Status s = readInt(e[0], key + "[][0]", 0, 1 << 30, id);
    if (s.ok()) s = readInt(e[1], key + "[][1]", 1, 256, k);
    if (!s.ok()) return s;
    cells[id] = k;
  }
  out.assign(cells.begin(), cells.end());
  return Status::success();
}

Status readSites(const json& v, std::vector<Vec2>& out) {
  const std::string key = "fracture.sites";
  if (!v.is_array() || v.size() > 256) return bad(key, "expected up to 256 [x, y] points");
  std::vector<Vec2> sites;
  for (const json& e : v) {
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number()) {
      return bad(key, "each site is [x, y] with numbers");
    }
    const Vec2 q(e[0].get<double>(), e[1].get<double>());
    if (!q.allFinite() || q.squaredNorm() > 1.0 + 1e-9) return bad(key, "sites lie in the unit disc (x² + y² ≤ 1)");
    sites.push_back(q);
  }
  out = std::move(sites);
  return Status::success();
}

json rampToJson(const Ramp& r) {
  json keys = json::array();
  for (const auto& k : r.keys) keys.push_back({k.first, k.second});
  return {{"keys", keys}, {"interp", r.interp == Ramp::Interp::Smooth ? "smooth" : "linear"}};
}

}  // namespace

Result<GroomParams> parseParams(std::string_view text, const GroomParams& base) {
  json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    return Result<GroomParams>::failure(Status::error(StatusCode::InvalidArgument, "parameters are not valid JSON"));
  }
  if (!doc.is_object()) {
    return Result<GroomParams>::failure(Status::error(StatusCode::InvalidArgument, "parameters must be a JSON object"));
  }
  GroomParams p = base;
  using Setter = std::function<Status(const json&)>;
  const std::map<std::string, Setter> setters = {
      {"lambda", [&](const json& v) { return readNumber(v, "lambda", 0, 100, p.field.lambda); }},
      {"field", [&](const json& v) {
         if (v == "auto") p.field.mode = FieldMode::Auto;
         else if (v == "harmonic") p.field.mode = FieldMode::Harmonic;
         else if (v == "fiedler") p.field.mode = FieldMode::Fiedler;
         else return bad("field", "expected \"auto\", \"harmonic\" or \"fiedler\"");
         return Status::success();
       }},
      {"nev", [&](const json& v) { return readInt(v, "nev", 2, 10, p.field.nev); }},
      {"isolines", [&](const json& v) {
         if (v == "auto") { p.rings.autoCount = true; return Status::success(); }
         p.rings.autoCount = false;
         return readInt(v, "isolines", 3, 512, p.rings.count);
       }},
      {"spacing", [&](const json& v) {
         if (v == "arclength") p.rings.spacing = Spacing::Arclength;
         else if (v == "isovalue") p.rings.spacing = Spacing::Isovalue;
         else return bad("spacing", "expected \"arclength\" or \"isovalue\"");
         return Status::success();
       }},
      {"pointsPerRing", [&](const json& v) { return readInt(v, "pointsPerRing", 4, 256, p.rings.pointsPerRing); }},
      {"denseValues", [&](const json& v) { return readInt(v, "denseValues", 16, 1024, p.rings.denseValues); }},
      {"maxTurnDegrees", [&](const json& v) { return readNumber(v, "maxTurnDegrees", 1, 90, p.rings.maxTurnDegrees); }},
      {"hairsPerTube", [&](const json& v) { return readInt(v, "hairsPerTube", 1, 200000, p.strands.hairsPerTube); }},
      {"smoothing", [&](const json& v) -> Status {
         if (!v.is_object()) return bad("smoothing", "expected {\"iterations\": n, \"strength\": s}");
         for (auto it = v.begin(); it != v.end(); ++it) {
           Status s = it.key() == "iterations" ? readInt(*it, "smoothing.iterations", 0, 100, p.strands.smoothingIterations)
                    : it.key() == "strength"   ? readNumber(*it, "smoothing.strength", 0, 1, p.strands.smoothingStrength)
                                               : bad("smoothing." + it.key(), "unknown key");
           if (!s.ok()) return s;
         }
         return Status::success();
       }},
      {"project", [&](const json& v) { return readBool(v, "project", p.strands.project); }},
      {"density", [&](const json& v) { return readRamp(v, "density", p.strands.density); }},
      {"jitter", [&](const json& v) { return readNumber(v, "jitter", 0, 1, p.strands.jitter); }},
      {"seed", [&](const json& v) { return readSeed(v, "seed", p.strands.seed); }},
      {"upsample", [&](const json& v) { return readInt(v, "upsample", 1, 8, p.strands.upsample); }},
      {"rootWidth", [&](const json& v) { return readNumber(v, "rootWidth", 1e-9, 1e6, p.strands.rootWidth); }},
      {"taper", [&](const json& v) { return readRamp(v, "taper", p.strands.taper); }},
      {"clump", [&](const json& v) -> Status {
         return readObject(v, "clump", {
             {"count", [&](const json& x) { return readInt(x, "clump.count", 0, 1024, p.style.clump.count); }},
             {"strength", [&](const json& x) { return readNumber(x, "clump.strength", 0, 1, p.style.clump.strength); }},
             {"profile", [&](const json& x) { return readRamp(x, "clump.profile", p.style.clump.profile); }},
         });
       }},
      {"frizz", [&](const json& v) -> Status {
         return readObject(v, "frizz", {
             {"amplitude", [&](const json& x) { return readNumber(x, "frizz.amplitude", 0, 4, p.style.frizz.amplitude); }},
             {"frequency", [&](const json& x) { return readNumber(x, "frizz.frequency", 0, 64, p.style.frizz.frequency); }},
             {"profile", [&](const json& x) { return readRamp(x, "frizz.profile", p.style.frizz.profile); }},
         });
       }},
      {"strays", [&](const json& v) -> Status {
         return readObject(v, "strays", {
             {"percent", [&](const json& x) { return readNumber(x, "strays.percent", 0, 100, p.style.strays.percent); }},
             {"distribution", [&](const json& x) { return readRamp(x, "strays.distribution", p.style.strays.distribution); }},
             {"amount", [&](const json& x) { return readNumber(x, "strays.amount", 0, 20, p.style.strays.amount); }},
             {"noise", [&](const json& x) { return readNumber(x, "strays.noise", 0, 1, p.style.strays.noise); }},
             {"length", [&](const json& x) { return readNumber(x, "strays.length", -0.9, 3, p.style.strays.length); }},
         });
       }},
      {"fracture", [&](const json& v) -> Status {
         FractureParams& f = p.fracture;
         return readObject(v, "fracture", {
             {"enabled", [&](const json& x) { return readBool(x, "fracture.enabled", f.enabled); }},
             {"cells", [&](const json& x) { return readInt(x, "fracture.cells", 1, 256, f.cells); }},
             {"tubeCells", [&](const json& x) { return readTubeCells(x, f.tubeCells); }},
             {"seed", [&](const json& x) { return readSeed(x, "fracture.seed", f.seed); }},
             {"sites", [&](const json& x) { return readSites(x, f.sites); }},
             {"section", [&](const json& x) { return readNumber(x, "fracture.section", 0, 1, f.section); }},
             {"separation", [&](const json& x) { return readNumber(x, "fracture.separation", 0, 0.95, f.separation); }},
             {"taper", [&](const json& x) { return readNumber(x, "fracture.taper", 0, 1, f.taper); }},
         });
       }},
      {"geodesic", [&](const json& v) { return readBool(v, "geodesic", p.geodesic); }},
      {"flipAll", [&](const json& v) { return readBool(v, "flipAll", p.flipAll); }},
      {"flip", [&](const json& v) -> Status {
         if (!v.is_array()) return bad("flip", "expected an array of tube ids");
         std::set<int> ids;
         for (const json& id : v) {
           int t = 0;
           Status s = readInt(id, "flip[]", 0, 1 << 30, t);
           if (!s.ok()) return s;
           ids.insert(t);
         }
         p.flipTubes = std::move(ids);
         return Status::success();
       }},
  };
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    auto setter = setters.find(it.key());
    if (setter == setters.end()) {
      return Result<GroomParams>::failure(bad(it.key(), "unknown parameter"));
    }
    Status s = setter->second(*it);
    if (!s.ok()) return Result<GroomParams>::failure(s);
  }
  return Result<GroomParams>::success(std::move(p));
}

std::string paramsToJson(const GroomParams& p) {
  json j;
  j["lambda"] = p.field.lambda;
  j["field"] = toString(p.field.mode);
  j["nev"] = p.field.nev;
  if (p.rings.autoCount) j["isolines"] = "auto";
  else j["isolines"] = p.rings.count;
  j["spacing"] = toString(p.rings.spacing);
  j["pointsPerRing"] = p.rings.pointsPerRing;
  j["denseValues"] = p.rings.denseValues;
  j["maxTurnDegrees"] = p.rings.maxTurnDegrees;
  j["hairsPerTube"] = p.strands.hairsPerTube;
  j["smoothing"] = {{"iterations", p.strands.smoothingIterations}, {"strength", p.strands.smoothingStrength}};
  j["project"] = p.strands.project;
  j["density"] = rampToJson(p.strands.density);
  j["jitter"] = p.strands.jitter;
  j["seed"] = p.strands.seed;
  j["upsample"] = p.strands.upsample;
  j["rootWidth"] = p.strands.rootWidth;
  j["taper"] = rampToJson(p.strands.taper);
  const StyleParams& st = p.style;
  j["clump"] = {{"count", st.clump.count}, {"strength", st.clump.strength}, {"profile", rampToJson(st.clump.profile)}};
  j["frizz"] = {{"amplitude", st.frizz.amplitude}, {"frequency", st.frizz.frequency},
                {"profile", rampToJson(st.frizz.profile)}};
  j["strays"] = {{"percent", st.strays.percent}, {"distribution", rampToJson(st.strays.distribution)},
                 {"amount", st.strays.amount}, {"noise", st.strays.noise}, {"length", st.strays.length}};
  json sites = json::array();
  for (const Vec2& q : p.fracture.sites) sites.push_back({q.x(), q.y()});
  json tubeCells = json::array();
  for (const auto& [id, k] : p.fracture.tubeCells) tubeCells.push_back({id, k});
  j["fracture"] = {{"enabled", p.fracture.enabled}, {"cells", p.fracture.cells}, {"tubeCells", tubeCells},
                   {"seed", p.fracture.seed}, {"sites", sites}, {"section", p.fracture.section},
                   {"separation", p.fracture.separation}, {"taper", p.fracture.taper}};
  j["geodesic"] = p.geodesic;
  j["flipAll"] = p.flipAll;
  j["flip"] = json(std::vector<int>(p.flipTubes.begin(), p.flipTubes.end()));
  return j.dump();
}

}  // namespace hairtubes
