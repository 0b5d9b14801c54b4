// JSON documents (idvo::ParseJson) and the schema validator on them (idvo::JsonSchema with the
// embedded schemas of schemas/), as inspect and report check stores and metrics files.

#include "common/json_schema.h"
#include "schemas/schemas.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  static const std::vector<JsonSchema> schemas = [] {
    std::vector<JsonSchema> all;
    for (const char* text : {schemas::kPoseMetrics, schemas::kSnippetStore, schemas::kDepthMetrics,
                             schemas::kPoseBatch}) {
      all.emplace_back(nlohmann::json::parse(text));
    }
    return all;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::RunReader([&] {
    const nlohmann::json doc = ParseJson(text, "fuzz.json");
    for (const JsonSchema& schema : schemas) schema.Validate(doc);
  });
  return 0;
}
