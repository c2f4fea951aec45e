#include "mesh/material_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(Material, DefaultsAreTheDocumentedOnes) {
  const Material m;
  EXPECT_EQ(m.base_color, glm::vec3(0.8f));
  EXPECT_FLOAT_EQ(m.roughness, 0.3f);
  EXPECT_FLOAT_EQ(m.metallic, 0.0f);
}

TEST(Material, FileSetsOnlyTheKeysItHas) {
  test::TempDir dir;
  const auto read = readMaterialFile(dir.write("m.json", R"({"roughness": 0.05, "base_color": [0.1, 0.2, 0.3]})"));
  ASSERT_TRUE(read) << read.error().message;
  Material m;
  read.value().applyTo(m);
  EXPECT_EQ(m.base_color, glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_FLOAT_EQ(m.roughness, 0.05f);
  EXPECT_FLOAT_EQ(m.metallic, 0.0f);  // untouched default
}

TEST(Material, FlagsOverrideTheFile) {
  MaterialOverrides file, flags;
  file.roughness = 0.5f;
  file.metallic = 1.0f;
  flags.roughness = 0.9f;
  Material m;
  flags.over(file).applyTo(m);
  EXPECT_FLOAT_EQ(m.roughness, 0.9f);
  EXPECT_FLOAT_EQ(m.metallic, 1.0f);
}

struct BadMaterial {
  const char* json;
  const char* message;
};

class MaterialFileErrors : public ::testing::TestWithParam<BadMaterial> {};

TEST_P(MaterialFileErrors, NameTheFileAndTheProblem) {
  test::TempDir dir;
  const std::string path = dir.write("bad.json", GetParam().json);
  const auto read = readMaterialFile(path);
  ASSERT_FALSE(read);
  EXPECT_THAT(read.error().message, StartsWith(path + ": "));
  EXPECT_THAT(read.error().message, HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    All, MaterialFileErrors,
    ::testing::Values(BadMaterial{"{", "not valid JSON"}, BadMaterial{"[1, 2]", "expected a JSON object"},
                      BadMaterial{R"({"rougness": 0.5})", "unknown key 'rougness'"},
                      BadMaterial{R"({"roughness": 0.001})", "roughness must be in [0.01, 1]"},
                      BadMaterial{R"({"roughness": "shiny"})", "roughness must be a number"},
                      BadMaterial{R"({"metallic": 2})", "metallic must be in [0, 1]"},
                      BadMaterial{R"({"base_color": [1, 0]})", "three numbers"},
                      BadMaterial{R"({"base_color": [1.5, 0, 0]})", "three components in [0, 1]"},
                      // Beyond float's range: the conversion would be undefined.
                      BadMaterial{R"({"roughness": 1e300})", "roughness must be in [0.01, 1]"},
                      BadMaterial{R"({"base_color": [1e300, 0, 0]})", "three components in [0, 1]"}));

TEST(Material, MissingFileIsAnError) {
  const auto read = readMaterialFile("/nonexistent/material.json");
  ASSERT_FALSE(read);
  EXPECT_THAT(read.error().message, HasSubstr("/nonexistent/material.json"));
}

}  // namespace
}  // namespace aplod
