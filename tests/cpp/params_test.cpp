// The parameter table (params.h): one source for the parser, the validator, the serialiser, the stage keys and
// the schema JSON. These tests hold the derived pieces to the table and to each other.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <string>

#include "hairtubes/params.h"
#include "hairtubes/pipeline.h"

namespace hairtubes {
namespace {

using nlohmann::json;

json schema() { return json::parse(paramSchemaJson()); }

// The value at a dotted key of a params JSON object.
json at(const json& params, const std::string& key) {
  const size_t dot = key.find('.');
  return dot == std::string::npos ? params.at(key) : params.at(key.substr(0, dot)).at(key.substr(dot + 1));
}

TEST(ParamSchema, KeysAreUniqueAndEveryEntryIsComplete) {
  std::set<std::string> keys;
  const json doc = schema();
  for (const json& p : doc["params"]) {
    const std::string key = p["key"];
    EXPECT_TRUE(keys.insert(key).second) << key;
    EXPECT_TRUE(p.contains("type") && p.contains("default") && p.contains("stage")) << key;
    EXPECT_FALSE(p["description"].get<std::string>().empty()) << key;
    const std::string type = p["type"];
    if (type == "number" || type == "integer" || type == "integerOrAuto") {
      ASSERT_TRUE(p.contains("min") && p.contains("max")) << key;
      EXPECT_LE(p["min"].get<double>(), p["max"].get<double>()) << key;
    }
    if (type == "enum") {
      EXPECT_GE(p["options"].size(), 2u) << key;
    }
    EXPECT_NE(findParam(key), nullptr) << key;
  }
  EXPECT_EQ(keys.size(), paramSchema().size());
  EXPECT_EQ(findParam("no.such.key"), nullptr);
}

TEST(ParamSchema, DefaultsAreTheStructsDefaultsAndLieInTheirRanges) {
  const json full = json::parse(paramsToJson(GroomParams{}));
  const json doc = schema();
  for (const json& p : doc["params"]) {
    const std::string key = p["key"];
    EXPECT_EQ(at(full, key), p["default"]) << key;
  }
  EXPECT_TRUE(validateParams(GroomParams{}).ok());
  // Spot checks against the structs (field.h, rings.h, strands.h, style.h).
  EXPECT_EQ(at(full, "hairsPerTube"), 4000);
  EXPECT_EQ(at(full, "isolines"), 32);
  EXPECT_EQ(at(full, "frizz.frequency"), 6.0);
  EXPECT_EQ(at(full, "field"), "auto");
}

TEST(ParamSchema, SerialiserCoversEveryKeyAndNothingElse) {
  const json full = json::parse(paramsToJson(GroomParams{}));
  size_t leaves = 0;
  for (auto it = full.begin(); it != full.end(); ++it) {
    const bool group = it->is_object() && !findParam(it.key());
    leaves += group ? it->size() : 1;
  }
  EXPECT_EQ(leaves, paramSchema().size());
}

TEST(ParseParams, RoundTripsEveryValue) {
  GroomParams p;
  p.field.lambda = 2.25;
  p.rings.autoIsolines = true;
  p.strands.seed = 9007199254740991ull;  // 2^53 − 1 survives
  p.style.frizz.profile.keys = {{0.0, 0.5}, {1.0, 2.0}};
  p.fracture.tubeCells = {{3, 7}, {9, 2}};
  p.fracture.sites = {Vec2(0.5, -0.25)};
  p.flipTubes = {1, 4};
  const std::string text = paramsToJson(p);
  Result<GroomParams> back = parseParams(text);
  ASSERT_TRUE(back.ok()) << back.status.message;
  EXPECT_EQ(paramsToJson(back.value), text);
}

TEST(ParseParams, NestedPartialObjectsMergeKeyByKey) {
  GroomParams base;
  base.fracture.seed = 42;
  Result<GroomParams> r = parseParams(R"({"fracture": {"enabled": true, "cells": 4}, "density": {"interp": "smooth"}})", base);
  ASSERT_TRUE(r.ok()) << r.status.message;
  EXPECT_TRUE(r.value.fracture.enabled);
  EXPECT_EQ(r.value.fracture.cells, 4);
  EXPECT_EQ(r.value.fracture.seed, 42u);                    // untouched key kept
  EXPECT_EQ(r.value.strands.density.interp, Ramp::Interp::Smooth);
  EXPECT_EQ(r.value.strands.density.keys, base.strands.density.keys);  // a ramp's keys kept when only interp given
}

TEST(ParseParams, ErrorsNameTheKeyPath) {
  auto message = [](const char* text) { return parseParams(text).status.message; };
  EXPECT_EQ(message(R"({"frizz": {"amplitude": 9}})"), "parameter \"frizz.amplitude\": must be between 0 and 4");
  EXPECT_EQ(message(R"({"frizz": {"amplitud": 1}})"), "parameter \"frizz.amplitud\": unknown key");
  EXPECT_EQ(message(R"({"hairs": 1})"), "parameter \"hairs\": unknown parameter");
  EXPECT_EQ(message(R"({"isolines": 2})"), "parameter \"isolines\": must be an integer from 3 to 512");
  EXPECT_EQ(message(R"({"isolines": "many"})"), "parameter \"isolines\": expected \"auto\" or an integer");
  EXPECT_EQ(message(R"({"field": "x"})"), "parameter \"field\": expected \"auto\", \"harmonic\" or \"fiedler\"");
  EXPECT_EQ(message(R"({"flip": [1, -2]})"), "parameter \"flip[1]\": must be an integer from 0 to 1073741824");
  EXPECT_EQ(message(R"({"fracture": {"tubeCells": [[0, 300]]}})"),
            "parameter \"fracture.tubeCells[0][1]\": must be an integer from 1 to 256");
  EXPECT_EQ(message(R"({"fracture": {"sites": [[1, 1]]}})"),
            "parameter \"fracture.sites[0]\": sites lie in the unit disc (x² + y² ≤ 1)");
  EXPECT_EQ(message(R"({"seed": 9007199254740992})"), "parameter \"seed\": must be an integer from 0 to 9007199254740991");
  EXPECT_EQ(message(R"({"clump": 3})"), "parameter \"clump\": expected an object");
  EXPECT_EQ(parseParams(R"({"frizz": {"amplitude": 9}})").status.code, StatusCode::InvalidArgument);
}

TEST(ParseParams, AFailedParseLeavesTheBaseAlone) {
  GroomParams base;
  base.strands.hairsPerTube = 123;
  Result<GroomParams> r = parseParams(R"({"hairsPerTube": 500, "lambda": -1})", base);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(base.strands.hairsPerTube, 123);
}

TEST(ValidateParams, RefusesValuesSetInCpp) {
  GroomParams p;
  p.strands.hairsPerTube = 0;
  EXPECT_EQ(validateParams(p).message, "parameter \"hairsPerTube\": must be an integer from 1 to 200000");
  GroomParams q;
  q.style.strays.length = -2;
  EXPECT_EQ(validateParams(q).message, "parameter \"strays.length\": must be between -0.9 and 3");
  GroomParams r;
  r.strands.taper.keys.clear();
  EXPECT_EQ(validateParams(r).message, "parameter \"taper.keys\": expected 1 to 64 [x, y] pairs");
}

TEST(PipelineSetParams, RefusesInvalidParamsAndKeepsTheCurrentOnes) {
  Pipeline pipeline;
  GroomParams good;
  good.strands.hairsPerTube = 77;
  ASSERT_TRUE(pipeline.setParams(good).ok());
  GroomParams bad = good;
  bad.rings.isolines = 2;
  Status s = pipeline.setParams(bad);
  EXPECT_EQ(s.code, StatusCode::InvalidArgument);
  EXPECT_EQ(s.message, "parameter \"isolines\": must be an integer from 3 to 512");
  EXPECT_EQ(pipeline.params().strands.hairsPerTube, 77);
  EXPECT_EQ(pipeline.params().rings.isolines, good.rings.isolines);
}

// A change of one key changes the key of its own stage and of no other.
TEST(StageKey, AKeyChangesOnlyItsStage) {
  const ParamStage stages[] = {ParamStage::Operators, ParamStage::Field, ParamStage::Rings, ParamStage::Orientation,
                               ParamStage::Strands, ParamStage::Fracture, ParamStage::Style, ParamStage::Debug};
  struct Case { const char* patch; ParamStage stage; };
  const Case cases[] = {
      {R"({"lambda": 2})", ParamStage::Operators},       {R"({"nev": 6})", ParamStage::Field},
      {R"({"isolines": 12})", ParamStage::Rings},        {R"({"flip": [2]})", ParamStage::Orientation},
      {R"({"hairsPerTube": 10})", ParamStage::Strands},  {R"({"taper": {"interp": "smooth"}})", ParamStage::Strands},
      {R"({"fracture": {"section": 0.5}})", ParamStage::Fracture},
      {R"({"frizz": {"amplitude": 0.5}})", ParamStage::Style}, {R"({"geodesic": true})", ParamStage::Debug},
  };
  const GroomParams base;
  for (const Case& c : cases) {
    Result<GroomParams> changed = parseParams(c.patch, base);
    ASSERT_TRUE(changed.ok()) << c.patch;
    for (ParamStage st : stages) {
      const bool differs = stageKey(base, st) != stageKey(changed.value, st);
      EXPECT_EQ(differs, st == c.stage) << c.patch << " stage " << toString(st);
    }
  }
}

}  // namespace
}  // namespace hairtubes

namespace hairtubes {

// The adversarial corpus: a density of zeros places no hair, and 1e999 is valid JSON no double holds.
TEST(ParseParams, ADensityOfZerosIsRefusedByName) {
  const Result<GroomParams> r = parseParams(R"({"density": {"interp": "linear", "keys": [[0, 0], [1, 0]]}})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status.code, StatusCode::InvalidArgument);
  EXPECT_NE(r.status.message.find("density.keys"), std::string::npos) << r.status.message;
  EXPECT_NE(r.status.message.find("zero everywhere"), std::string::npos) << r.status.message;
  EXPECT_TRUE(parseParams(R"({"density": {"keys": [[0, 0], [1, 0.001]]}})").ok());
  // The taper may be zero everywhere (zero-width strands are strands).
  EXPECT_TRUE(parseParams(R"({"taper": {"keys": [[0, 0], [1, 0]]}})").ok());
  GroomParams p;
  p.strands.density.keys = {{0, 0}, {1, 0}};
  EXPECT_FALSE(validateParams(p).ok());
}

TEST(ParseParams, ANumberNoDoubleHoldsNamesItsKey) {
  const Result<GroomParams> r = parseParams(R"({"hairsPerTube": 1e999})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status.code, StatusCode::InvalidArgument);
  EXPECT_EQ(r.status.message.rfind("parameter \"hairsPerTube\": the number is out of range (at byte", 0), 0u) << r.status.message;
  const Result<GroomParams> nested = parseParams(R"({"frizz": {"amplitude": -1e400}})");
  ASSERT_FALSE(nested.ok());
  EXPECT_EQ(nested.status.message.rfind("parameter \"amplitude\": the number is out of range", 0), 0u) << nested.status.message;
  const Result<GroomParams> broken = parseParams(R"({"hairsPerTube": 12,,})");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status.message.find("not valid JSON"), std::string::npos) << broken.status.message;
}

}  // namespace hairtubes
