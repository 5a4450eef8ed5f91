// libFuzzer target: the params / style JSON (params.cpp). Any text gives params that validate and survive a
// round trip through paramsToJson, or a clean InvalidArgument.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "hairtubes/params.h"

using namespace hairtubes;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const Result<GroomParams> r = parseParams(text);
  if (!r.ok()) {
    fuzzcheck::status(r.status);
    fuzzcheck::expect(r.status.code == StatusCode::InvalidArgument, "params refused with another code",
                      r.status.message);
    return 0;
  }
  const Status valid = validateParams(r.value);
  fuzzcheck::expect(valid.ok(), "parsed params that do not validate", valid.message);
  const std::string once = paramsToJson(r.value);
  const Result<GroomParams> again = parseParams(once);
  fuzzcheck::expect(again.ok(), "paramsToJson's output refused", again.status.message);
  fuzzcheck::expect(paramsToJson(again.value) == once, "params changed in a round trip", once);
  for (ParamStage s : {ParamStage::Operators, ParamStage::Field, ParamStage::Rings, ParamStage::Orientation,
                       ParamStage::Strands, ParamStage::Fracture, ParamStage::Style})
    fuzzcheck::expect(stageKey(r.value, s) == stageKey(again.value, s), "a stage key changed in a round trip");
  return 0;
}
