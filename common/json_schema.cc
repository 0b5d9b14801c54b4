#include "common/json_schema.h"

#include "common/error.h"

#include <algorithm>
#include <regex>
#include <set>
#include <stdexcept>

namespace idvo {

std::string DumpJson(const nlohmann::json& value, int indent) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json ParseJson(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann reports a byte offset; name the line.
    const size_t offset = std::min(static_cast<size_t>(e.byte), text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
    throw InputError(source, line, std::string("is not valid JSON (") + e.what() + ")");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, 0, std::string("is not valid JSON (") + e.what() + ")");
  }
}
namespace {

using nlohmann::json;

const std::set<std::string>& KnownKeywords() {
  static const std::set<std::string> keywords = {
      // validation
      "type", "properties", "required", "additionalProperties", "items", "minItems", "maxItems",
      "enum", "const", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "minLength",
      "pattern", "oneOf", "anyOf", "allOf", "$ref",
      // annotations and structure
      "$schema", "$id", "$defs", "$comment", "title", "description", "default", "examples",
      "x-unit"};
  return keywords;
}

std::string TypeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "integer";
    case json::value_t::number_float:
      return "number";
    case json::value_t::string:
      return "string";
    case json::value_t::array:
      return "array";
    case json::value_t::object:
      return "object";
    default:
      return "unknown";
  }
}

bool HasType(const json& value, const std::string& type) {
  if (type == "number") return value.is_number();
  if (type == "integer") {
    if (value.is_number_integer()) return true;
    if (value.is_number_float()) {
      const double d = value.get<double>();
      return d == static_cast<double>(static_cast<long long>(d));
    }
    return false;
  }
  return TypeName(value) == type;
}

std::string Escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

}  // namespace

namespace {

// Every keyword of every subschema is one this validator implements, checked when the schema is
// loaded: a schema is never half-checked because a keyword was skipped where no data reached.
void CheckKeywords(const json& schema, const std::string& where, int depth) {
  if (depth > 64) throw std::invalid_argument("schema nested too deep at " + where);
  if (schema.is_boolean()) return;
  if (!schema.is_object())
    throw std::invalid_argument("schema node " + where + " is not an object");
  for (const auto& item : schema.items()) {
    const std::string& key = item.key();
    if (KnownKeywords().count(key) == 0)
      throw std::invalid_argument("unsupported schema keyword \"" + key + "\" at " + where);
    const json& v = item.value();
    const std::string at = where + "/" + key;
    if (key == "properties" || key == "$defs") {
      if (!v.is_object()) throw std::invalid_argument(at + " is not an object");
      for (const auto& sub : v.items()) CheckKeywords(sub.value(), at + "/" + sub.key(), depth + 1);
    } else if (key == "items" || key == "additionalProperties") {
      if (!v.is_object() && !v.is_boolean())
        throw std::invalid_argument(at + ": only a schema is supported (not a list of them)");
      CheckKeywords(v, at, depth + 1);
    } else if (key == "oneOf" || key == "anyOf" || key == "allOf") {
      if (!v.is_array() || v.empty()) throw std::invalid_argument(at + " is not a list of schemas");
      for (size_t i = 0; i < v.size(); ++i)
        CheckKeywords(v[i], at + "/" + std::to_string(i), depth + 1);
    } else if (key == "$ref") {
      if (!v.is_string() || v.get<std::string>().rfind("#/", 0) != 0)
        throw std::invalid_argument(at +
                                    ": only references inside the schema (#/...) are supported");
    }
  }
}

}  // namespace

JsonSchema::JsonSchema(json schema) : root_(std::move(schema)) { CheckKeywords(root_, "#", 0); }

std::vector<std::string> JsonSchema::Validate(const json& document) const {
  std::vector<std::string> errors;
  Check(root_, document, "", &errors, 0);
  return errors;
}

const json& JsonSchema::Resolve(const std::string& ref) const {
  if (ref.rfind("#/", 0) != 0) throw std::invalid_argument("unsupported $ref: " + ref);
  return root_.at(json::json_pointer(ref.substr(1)));
}

namespace {

// The keywords about a single value: enum, const, the number bounds, the string length and
// pattern. Each failure is reported through `fail`.
template <typename Fail>
void CheckScalarKeywords(const json& schema, const json& value, const Fail& fail) {
  if (schema.contains("enum")) {
    bool found = false;
    for (const auto& option : schema["enum"]) found = found || option == value;
    if (!found) fail("value " + DumpJson(value) + " is not one of " + DumpJson(schema["enum"]));
  }
  if (schema.contains("const") && schema["const"] != value) {
    fail("expected " + DumpJson(schema["const"]) + ", found " + DumpJson(value));
  }
  if (value.is_number()) {
    const double v = value.get<double>();
    if (schema.contains("minimum") && v < schema["minimum"].get<double>()) {
      fail("value " + DumpJson(value) + " is below the minimum " + DumpJson(schema["minimum"]));
    }
    if (schema.contains("maximum") && v > schema["maximum"].get<double>()) {
      fail("value " + DumpJson(value) + " is above the maximum " + DumpJson(schema["maximum"]));
    }
    if (schema.contains("exclusiveMinimum") && v <= schema["exclusiveMinimum"].get<double>()) {
      fail("value " + DumpJson(value) + " must be above " + DumpJson(schema["exclusiveMinimum"]));
    }
    if (schema.contains("exclusiveMaximum") && v >= schema["exclusiveMaximum"].get<double>()) {
      fail("value " + DumpJson(value) + " must be below " + DumpJson(schema["exclusiveMaximum"]));
    }
  }
  if (value.is_string()) {
    const std::string s = value.get<std::string>();
    // A length in code points, as the standard counts it (not UTF-8 bytes).
    const size_t length = static_cast<size_t>(std::count_if(
        s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
    if (schema.contains("minLength") && length < schema["minLength"].get<size_t>()) {
      fail("string shorter than " + DumpJson(schema["minLength"]));
    }
    if (schema.contains("pattern") &&
        !std::regex_search(s, std::regex(schema["pattern"].get<std::string>()))) {
      fail("\"" + s + "\" does not match " + DumpJson(schema["pattern"]));
    }
  }
}

}  // namespace

void JsonSchema::Check(const json& schema, const json& value, const std::string& where,
                       std::vector<std::string>* errors, int depth) const {
  if (depth > 64) throw std::invalid_argument("schema recursion too deep at " + where);
  if (schema.is_boolean()) {
    if (!schema.get<bool>()) errors->push_back(where + ": not allowed here");
    return;
  }
  if (!schema.is_object()) throw std::invalid_argument("schema node is not an object");
  for (const auto& item : schema.items()) {
    if (KnownKeywords().count(item.key()) == 0) {
      throw std::invalid_argument("unsupported schema keyword \"" + item.key() + "\"");
    }
  }
  const std::string here = where.empty() ? "/" : where;
  auto fail = [&](const std::string& message) { errors->push_back(here + ": " + message); };

  if (schema.contains("$ref")) Check(Resolve(schema["$ref"]), value, where, errors, depth + 1);

  if (schema.contains("type")) {
    const json& type = schema["type"];
    bool ok = false;
    std::string expected;
    if (type.is_string()) {
      ok = HasType(value, type.get<std::string>());
      expected = type.get<std::string>();
    } else {
      for (const auto& t : type) {
        ok = ok || HasType(value, t.get<std::string>());
        expected += (expected.empty() ? "" : " or ") + t.get<std::string>();
      }
    }
    if (!ok) {
      fail("expected " + expected + ", found " + TypeName(value));
      return;  // further keywords would only repeat the type error
    }
  }
  CheckScalarKeywords(schema, value, fail);
  if (value.is_array()) {
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<size_t>()) {
      fail("expected at least " + DumpJson(schema["minItems"]) + " items, found " +
           std::to_string(value.size()));
    }
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<size_t>()) {
      fail("expected at most " + DumpJson(schema["maxItems"]) + " items, found " +
           std::to_string(value.size()));
    }
    if (schema.contains("items")) {
      for (size_t i = 0; i < value.size(); ++i) {
        Check(schema["items"], value[i], where + "/" + std::to_string(i), errors, depth + 1);
      }
    }
  }
  if (value.is_object()) {
    if (schema.contains("required")) {
      for (const auto& key : schema["required"]) {
        if (!value.contains(key.get<std::string>())) {
          fail("missing required property \"" + key.get<std::string>() + "\"");
        }
      }
    }
    const json empty = json::object();
    const json& properties = schema.contains("properties") ? schema["properties"] : empty;
    for (const auto& item : value.items()) {
      const std::string child = where + "/" + Escape(item.key());
      if (properties.contains(item.key())) {
        Check(properties[item.key()], item.value(), child, errors, depth + 1);
      } else if (schema.contains("additionalProperties")) {
        Check(schema["additionalProperties"], item.value(), child, errors, depth + 1);
      }
    }
  }
  auto count_valid = [&](const json& options) {
    int valid = 0;
    for (const auto& option : options) {
      std::vector<std::string> sub;
      Check(option, value, where, &sub, depth + 1);
      if (sub.empty()) ++valid;
    }
    return valid;
  };
  if (schema.contains("oneOf") && count_valid(schema["oneOf"]) != 1) {
    fail("must match exactly one of the oneOf alternatives");
  }
  if (schema.contains("anyOf") && count_valid(schema["anyOf"]) == 0) {
    fail("must match at least one of the anyOf alternatives");
  }
  if (schema.contains("allOf")) {
    for (const auto& option : schema["allOf"]) Check(option, value, where, errors, depth + 1);
  }
}

}  // namespace idvo
