// The groom parameters and their schema: one table (params.cpp) that every other place derives from.
//
// Each parameter has a key path ("frizz.amplitude"), a type, its default (read from the structs below, so the
// defaults are written once, beside the code that uses them), a range or a set of options, the pipeline stage
// whose cache it invalidates, and a one-line description. From the table come:
//   - parseParams (JSON → params) and validateParams (params → status), used by the JSON parser and by
//     Pipeline::setParams alike;
//   - paramsToJson (the full params object) and stageKey (the cache key of one stage's inputs);
//   - paramSchemaJson: Pipeline.schema() in the bindings, `hairtubes params --json` in the CLI, and through
//     them the app's link schema, the UI's ranges and the README's parameter table.
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "hairtubes/field.h"
#include "hairtubes/fracture.h"
#include "hairtubes/rings.h"
#include "hairtubes/status.h"
#include "hairtubes/strands.h"
#include "hairtubes/style.h"

namespace hairtubes {

// Limits checked before anything big is allocated (pipeline.cpp): a groom over them is refused with
// ResourceLimit naming the numbers, instead of running out of memory or solving for minutes.
struct LimitParams {
  double strandMemoryGB = 1.5;      // strand buffers of one groom (the core's strand sets + the assembled
                                    // buffers), in GB = 1e9 bytes; wasm32's heap ends at 2 GB
  int tubeVertices = 250000;        // vertices per piece; the field solve of a bigger one takes tens of seconds
};

struct GroomParams {
  FieldParams field;
  RingParams rings;
  StrandParams strands;
  FractureParams fracture;       // splits tubes into sub-tubes before strands (a strands-stage input)
  StyleParams style;             // clump, frizz, strays: applied while assembling the buffers
  bool geodesic = false;         // also the heat-method distance from each tube's root (debug layer only:
                                 // the education mode's Figure 3); never changes strands
  bool flipAll = false;          // global override: reverse every tube's automatic root choice
  std::set<int> flipTubes;       // per-tube override
  LimitParams limits;            // checked before building; in no stage's key
};

enum class ParamType {
  Number,         // a finite number in [min, max]
  Integer,        // an integer in [min, max] (seeds go up to 2^53 − 1: they survive a JavaScript number)
  IntegerOrAuto,  // "auto" or an integer in [min, max]
  Boolean,
  Enum,           // one of `options`
  Ramp,           // {"keys": [[x, y], …] (1..64 keys, x ∈ [0, 1], y ∈ [0, 1e6]), "interp": "linear"|"smooth"}
  TubeIds,        // a list of tube ids (integers in [0, 2^30]), at most maxItems
  TubeCells,      // a list of [tube id, cells] with cells in [min, max], at most maxItems
  Sites,          // a list of [x, y] points in the unit disc, at most maxItems
};

// The stage a change invalidates (and everything downstream of it). Orientation, fracture and style are
// per tube: a flip of one tube or one tube's cell count leaves the other tubes' caches alone.
// Limits invalidates nothing: a limit is checked on every run.
enum class ParamStage { Operators, Field, Rings, Orientation, Strands, Fracture, Style, Debug, Limits };

struct ParamSpec {
  std::string key;                    // "lambda", "frizz.amplitude"
  ParamType type = ParamType::Number;
  double min = 0, max = 0;            // Number, Integer, IntegerOrAuto; TubeCells: the cells per entry
  std::vector<std::string> options;   // Enum
  size_t maxItems = 0;                // TubeIds, TubeCells, Sites
  bool nonZero = false;               // Ramp: some key's y must be above 0 (a density of zeros places no hair)
  ParamStage stage = ParamStage::Strands;
  std::string description;
};

// Every parameter, in the order of the params JSON (and of the README's table).
const std::vector<ParamSpec>& paramSchema();
const ParamSpec* findParam(std::string_view key);

// {"params": [{"key", "type", "default", "min"?, "max"?, "options"?, "maxItems"?, "stage", "description"}, …]}
std::string paramSchemaJson();

// The deepest nesting of arrays and objects parseParams accepts (the params document itself is 4 deep); the
// app's validator and the CLI apply the same limit (web/core/params.ts).
constexpr int kMaxParamsDepth = 64;

// JSON <-> params. parseParams applies the keys present in `json` on top of `base` (nested objects key by key,
// a ramp's "keys" and "interp" separately) and validates each; InvalidArgument names the key path.
Result<GroomParams> parseParams(std::string_view json, const GroomParams& base = GroomParams{});
std::string paramsToJson(const GroomParams& params);

// Every value within its schema range (what setParams checks: params built in C++ never skip the table).
Status validateParams(const GroomParams& params);

// The values of one stage's parameters as one string: equal strings ⇔ equal inputs (the stage cache keys).
std::string stageKey(const GroomParams& params, ParamStage stage);

const char* toString(ParamType type);
const char* toString(ParamStage stage);

}  // namespace hairtubes
