// The core's version is package.json's (wasm/CMakeLists.txt reads it and compiles it in).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "hairtubes/version.h"

TEST(Version, IsPackageJsonVersion) {
  const std::string path = HT_FIXTURES_DIR "/../../package.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot open " << path;
  const auto pkg = nlohmann::json::parse(in);
  EXPECT_EQ(std::string(hairtubes::version()), pkg.at("version").get<std::string>());
}
