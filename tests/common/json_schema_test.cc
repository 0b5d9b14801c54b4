#include "common/json_schema.h"

#include "common/error.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace idvo {
namespace {

using nlohmann::json;

const json kSchema = json::parse(R"({
  "type": "object",
  "required": ["name", "values"],
  "additionalProperties": false,
  "properties": {
    "name": {"type": "string", "minLength": 1, "pattern": "^[a-z]+$"},
    "kind": {"enum": ["a", "b"]},
    "values": {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/value"}},
    "version": {"const": 1}
  },
  "$defs": {"value": {"type": ["number", "null"], "minimum": 0}}
})");

// Every refusal of the JSON parser is an InputError naming the source and, for a syntax error,
// the line: a number beyond double (1e999) used to end in an internal error.
TEST(ParseJson, RefusalsNameTheSourceAndLine) {
  EXPECT_EQ(ParseJson("{\"a\": [1, 2]}", "x.json")["a"][1], 2);
  try {
    ParseJson("{\"a\": 1,\n \"b\": 1e999}", "big.json");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("big.json: is not valid JSON", 0), 0u) << e.what();
  }
  try {
    ParseJson("{\"a\": 1,\n \"b\": }", "bad.json");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.json:2: is not valid JSON", 0), 0u) << e.what();
  }
}

TEST(JsonSchema, AcceptsValidDocument) {
  JsonSchema schema(kSchema);
  EXPECT_TRUE(
      schema.Validate(json::parse(R"({"name": "abc", "values": [1, 2.5, null], "version": 1})"))
          .empty());
}

TEST(JsonSchema, ReportsEachViolationWithPointer) {
  JsonSchema schema(kSchema);
  const auto errors = schema.Validate(json::parse(
      R"({"name": "ABC", "kind": "c", "values": [-1, "x"], "extra": 1, "version": 2})"));
  ASSERT_EQ(errors.size(), 6u);
  auto has = [&](const std::string& prefix) {
    for (const auto& e : errors) {
      if (e.rfind(prefix, 0) == 0) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("/name:"));
  EXPECT_TRUE(has("/kind:"));
  EXPECT_TRUE(has("/values/0:"));
  EXPECT_TRUE(has("/values/1:"));
  EXPECT_TRUE(has("/extra:"));
  EXPECT_TRUE(has("/version:"));
}

// A value read from a binary file (an HDF5 attribute) need not be UTF-8: the report shows it with
// U+FFFD instead of throwing from the message's dump.
TEST(JsonSchema, ReportsAValueThatIsNotUtf8) {
  JsonSchema schema(kSchema);
  json doc = json::parse(R"({"name": "abc", "values": [1], "version": 1})");
  doc["kind"] = std::string("a\x93");
  const auto errors = schema.Validate(doc);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("/kind: value \"a\xef\xbf\xbd\" is not one of"), std::string::npos)
      << errors[0];
}

TEST(JsonSchema, ReportsMissingRequired) {
  JsonSchema schema(kSchema);
  const auto errors = schema.Validate(json::parse(R"({"name": "abc"})"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("values"), std::string::npos);
}

TEST(JsonSchema, IntegerTypeAcceptsWholeFloatsOnly) {
  JsonSchema schema(json::parse(R"({"type": "integer"})"));
  EXPECT_TRUE(schema.Validate(json(3)).empty());
  EXPECT_TRUE(schema.Validate(json(3.0)).empty());
  EXPECT_FALSE(schema.Validate(json(3.5)).empty());
}

TEST(JsonSchema, OneOfNeedsExactlyOne) {
  JsonSchema schema(json::parse(R"({"oneOf": [{"type": "number"}, {"minimum": 0}]})"));
  EXPECT_TRUE(schema.Validate(json(-1)).empty());
  EXPECT_FALSE(schema.Validate(json(1)).empty());  // both match
}

// Refused when the schema is loaded, wherever the keyword sits (also where no document would
// reach it), so that a schema is never half-checked.
TEST(JsonSchema, UnknownKeywordIsRejectedWhenLoaded) {
  EXPECT_THROW(JsonSchema(json::parse(R"({"patternProperties": {}})")), std::invalid_argument);
  EXPECT_THROW(JsonSchema(json::parse(R"({"oneOf": [{"type": "string"}, {"uniqueItems": true}]})")),
               std::invalid_argument);
  EXPECT_THROW(JsonSchema(json::parse(R"({"$defs": {"a": {"maxLength": 3}}})")),
               std::invalid_argument);
  EXPECT_THROW(JsonSchema(json::parse(R"({"items": [{"type": "string"}]})")),
               std::invalid_argument);
  EXPECT_THROW(JsonSchema(json::parse(R"({"$ref": "http://example.com/s.json"})")),
               std::invalid_argument);
}

}  // namespace
}  // namespace idvo
