// Our JSON Schema validator against the official JSON-Schema-Test-Suite (Debian's
// json-schema-test-suite, /usr/share/json-schema-test-suite): every test group of every keyword
// we implement either gets every verdict right, or its schema is refused at load time because it
// uses something we do not implement (a keyword, a list-form "items", a remote $ref). The
// suite's newest draft in Debian 12 is draft 7; where draft 7 and 2020-12 (ours) differ, the
// group is named below with the reason.
#include "common/json_schema.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

namespace idvo {
namespace {

const char* SuiteDir() {
  const char* env = std::getenv("IDVO_JSON_SCHEMA_TEST_SUITE");
  return env != nullptr ? env : "/usr/share/json-schema-test-suite/tests/draft7";
}

// Draft 7 ignores the siblings of $ref; 2020-12, which our schemas follow, applies them.
const std::set<std::string> kDraftDifferences = {"ref overrides any sibling keywords"};

struct Tally {
  int groups = 0, refused = 0, tests = 0, failed = 0;
};

Tally RunFile(const fs::path& file) {
  std::ifstream in(file);
  const nlohmann::json groups = nlohmann::json::parse(in);
  Tally t;
  for (const auto& group : groups) {
    const std::string description = group.at("description");
    if (kDraftDifferences.count(description) != 0) continue;
    ++t.groups;
    std::optional<JsonSchema> schema;
    try {
      schema.emplace(group.at("schema"));
    } catch (const std::invalid_argument&) {
      ++t.refused;
      continue;
    }
    for (const auto& test : group.at("tests")) {
      ++t.tests;
      const bool expected = test.at("valid");
      bool valid = false;
      try {
        valid = schema->Validate(test.at("data")).empty();
      } catch (const std::invalid_argument& e) {
        ADD_FAILURE() << file.filename() << ": \"" << description << "\" was loaded but threw "
                      << e.what();
        ++t.failed;
        continue;
      }
      if (valid != expected) {
        ++t.failed;
        ADD_FAILURE() << file.filename() << ": \"" << description << "\" / \""
                      << test.at("description").get<std::string>() << "\": expected "
                      << (expected ? "valid" : "invalid");
      }
    }
  }
  return t;
}

TEST(JsonSchemaTestSuite, EveryImplementedKeywordGetsEveryVerdictRight) {
  if (!fs::is_directory(SuiteDir())) {
    GTEST_SKIP() << SuiteDir() << " not found (Debian package json-schema-test-suite)";
  }
  // The keywords JsonSchema implements, by their test files.
  const std::vector<std::string> keywords = {"type",
                                             "properties",
                                             "required",
                                             "additionalProperties",
                                             "items",
                                             "minItems",
                                             "maxItems",
                                             "enum",
                                             "const",
                                             "minimum",
                                             "maximum",
                                             "exclusiveMinimum",
                                             "exclusiveMaximum",
                                             "minLength",
                                             "pattern",
                                             "oneOf",
                                             "anyOf",
                                             "allOf",
                                             "ref",
                                             "boolean_schema"};
  Tally all;
  for (const std::string& keyword : keywords) {
    const fs::path file = fs::path(SuiteDir()) / (keyword + ".json");
    ASSERT_TRUE(fs::exists(file)) << file;
    const Tally t = RunFile(file);
    // Not vacuous: every keyword's own file runs tests through a loaded schema.
    EXPECT_GT(t.tests, 0) << keyword << ": every group refused";
    all.groups += t.groups;
    all.refused += t.refused;
    all.tests += t.tests;
    all.failed += t.failed;
  }
  std::cout << "JSON-Schema-Test-Suite draft 7: " << all.groups << " groups, " << all.refused
            << " refused at load, " << all.tests << " tests run, " << all.failed << " failed\n";
  EXPECT_EQ(all.failed, 0);
}

}  // namespace
}  // namespace idvo
