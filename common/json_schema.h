#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace idvo {

// Parses JSON read from `source` (a file, or a file and its attribute). Anything nlohmann refuses
// (a syntax error, a number beyond double such as 1e999, invalid UTF-8) is an InputError naming
// `source` and the line, never an internal error.
nlohmann::json ParseJson(const std::string& text, const std::string& source);
// `value` as JSON text (`indent` as nlohmann's dump). Bytes that are not UTF-8 (a file name in
// Latin-1, say) become U+FFFD instead of an exception after all the work is done.
std::string DumpJson(const nlohmann::json& value, int indent = -1);

// A small JSON Schema validator for the schemas of `schemas/` (draft 2020-12 keywords:
// type, properties, required, additionalProperties, items, minItems, maxItems, enum, const,
// minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength, pattern, oneOf, anyOf,
// allOf, $ref to `#/$defs/...`; annotations such as title and description are ignored).
// A keyword outside that set (anywhere in the schema, checked when it is loaded) is a
// programmer error in the schema and throws
// std::invalid_argument, so a schema can never be silently half-checked.
class JsonSchema {
 public:
  explicit JsonSchema(nlohmann::json schema);

  // Returns one message per violation, `/json/pointer: what`; empty when valid.
  std::vector<std::string> Validate(const nlohmann::json& document) const;

 private:
  void Check(const nlohmann::json& schema, const nlohmann::json& value, const std::string& where,
             std::vector<std::string>* errors, int depth) const;
  const nlohmann::json& Resolve(const std::string& ref) const;

  nlohmann::json root_;
};

}  // namespace idvo
