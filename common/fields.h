#pragma once

// Options described once. An options struct lists its fields in a static `Fields` template,
// each with its key, help, unit and valid range:
//
//   struct LossOptions {
//     double w_3d = 0.1;  // w4
//     template <typename Visit>
//     static void Fields(Visit&& v) {
//       v(IDVO_FIELD(LossOptions, w_3d).Help("Weight w4 of the 3D alignment").AtLeast(0));
//     }
//   };
//
// and everything else is derived from that list: the range checks (CheckFields), JSON in and
// out (FieldsToJson / ReadFields: options.json, checkpoints), the command-line flags and the
// TOML config keys (cli/field_flags.h; the flag is "--" + the key with dashes unless Flag()
// names another). A nested struct with its own `Fields` is a JSON object of its own (with
// Inline(), its fields are recorded in the parent's object) and its flags join the parent's. Enums
// are IDVO_ENUM's (common/enum_names.h), read and written by name. Checks between fields stay in
// the struct's hand-written Check(), after CheckFields.
//
// Why our own and not a library: Boost.Describe or visit_struct would give the member list
// but not the help, range and flag, which are most of what is declared here; this is one
// header and member pointers, so the same list serves the JSON reader, the checks and
// CLI11 alike.

#include "common/enum_names.h"
#include "common/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace idvo {

// What a field declares besides its member and key.
struct FieldSpec {
  std::string flag;  // empty: "--" + key with '_' -> '-'
  bool has_flag = true;
  std::string help;
  std::string unit;
  std::optional<double> min, max;  // the valid range of a number (inclusive unless *_open)
  bool min_open = false, max_open = false;
  bool required = false;         // a string that must be given (and a required flag)
  bool negated = false;          // a bool whose flag sets it false ("--no-dhem")
  bool hidden = false;           // a flag left out of --help (tests only)
  bool recorded = true;          // written to / read from JSON (options.json, checkpoints)
  bool per_invocation = false;   // a setting of this command, not of the run: a resume takes it
                                 // from the command line, not from the record
  bool null_when_empty = false;  // a string recorded as null when empty ("none given")
  bool inline_fields = false;    // a nested struct whose fields are recorded in the parent's object
  bool yes_no = false;           // a bool whose flag takes a value, yes or no
  bool repeated = false;         // a list given by repeating its flag (no ',' splitting)
  std::string group;             // the flag's group in --help (a nested struct's: its fields')
};

template <typename S, typename T>
struct Field {
  T S::*member;
  const char* key;
  FieldSpec spec;
  std::optional<T> legacy;     // the value of records from before the field existed
  std::optional<T> switch_to;  // the flag takes no value and sets the field to this one

  Field& Flag(const char* flag) {
    spec.flag = flag;
    return *this;
  }
  Field& NoFlag() {
    spec.has_flag = false;
    return *this;
  }
  Field& Help(const char* help) {
    spec.help = help;
    return *this;
  }
  Field& Unit(const char* unit) {
    spec.unit = unit;
    return *this;
  }
  Field& AtLeast(double v) {
    spec.min = v;
    return *this;
  }
  Field& Above(double v) {
    spec.min = v;
    spec.min_open = true;
    return *this;
  }
  Field& AtMost(double v) {
    spec.max = v;
    return *this;
  }
  Field& Below(double v) {
    spec.max = v;
    spec.max_open = true;
    return *this;
  }
  Field& Range(double lo, double hi) { return AtLeast(lo).AtMost(hi); }
  Field& Required() {
    spec.required = true;
    return *this;
  }
  Field& Negated() {
    spec.negated = true;
    return *this;
  }
  Field& Hidden() {
    spec.hidden = true;
    return *this;
  }
  Field& NotRecorded() {
    spec.recorded = false;
    return *this;
  }
  Field& PerInvocation() {
    spec.per_invocation = true;
    return *this;
  }
  // The key in JSON (and of the default flag) when it is not the member's name.
  Field& Key(const char* json_key) {
    key = json_key;
    return *this;
  }
  Field& NullWhenEmpty() {
    spec.null_when_empty = true;
    return *this;
  }
  Field& Inline() {
    spec.inline_fields = true;
    return *this;
  }
  Field& YesNo() {
    spec.yes_no = true;
    return *this;
  }
  // A list whose items may hold commas (file names): one item per flag, the flag repeated.
  Field& Repeated() {
    spec.repeated = true;
    return *this;
  }
  Field& Group(const char* group) {
    spec.group = group;
    return *this;
  }
  // A flag without a value that sets the field to `value` ("--resize-disparity").
  Field& SwitchTo(T value) {
    switch_to = std::move(value);
    return *this;
  }
  Field& Legacy(T value) {
    legacy = std::move(value);
    return *this;
  }

  // The flag's names as CLI11 takes them ("-o,--out"); empty without a flag.
  std::string FlagNames() const {
    if (!spec.has_flag) return "";
    return spec.flag.empty() ? Name() : spec.flag;
  }

  // The name in messages: the flag when there is one (its long name of "-o,--out"), else the key.
  std::string Name() const {
    if (!spec.has_flag) return key;
    if (!spec.flag.empty()) {
      const size_t comma = spec.flag.rfind(',');
      return comma == std::string::npos ? spec.flag : spec.flag.substr(comma + 1);
    }
    std::string flag = std::string("--") + key;
    for (char& c : flag)
      if (c == '_') c = '-';
    return flag;
  }
};

template <typename S, typename T>
Field<S, T> MakeField(T S::*member, const char* key) {
  return Field<S, T>{member, key, {}, std::nullopt, std::nullopt};
}

// `&Struct::member, "member"`: the key is the member's name.
#define IDVO_FIELD(Struct, member) ::idvo::MakeField(&Struct::member, #member)

namespace fields_detail {

struct NullVisitor {
  template <typename F>
  void operator()(const F&) const {}
};

template <typename T, typename = void>
struct HasFields : std::false_type {};
template <typename T>
struct HasFields<T, std::void_t<decltype(T::Fields(std::declval<NullVisitor&>()))>>
    : std::true_type {};

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};

template <typename T, typename = void>
struct HasCheck : std::false_type {};
template <typename T>
struct HasCheck<T, std::void_t<decltype(std::declval<const T&>().Check())>> : std::true_type {};

template <typename T>
std::string Show(const T& v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

template <typename S, typename T>
void CheckValue(const Field<S, T>& f, const T& value) {
  const FieldSpec& s = f.spec;
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    const auto x = static_cast<double>(value);
    const bool finite = !std::is_floating_point_v<T> || std::isfinite(x);
    const bool low = !s.min || (s.min_open ? x > *s.min : x >= *s.min);
    const bool high = !s.max || (s.max_open ? x < *s.max : x <= *s.max);
    if (finite && low && high) return;
    std::string range;
    if (s.min && s.max) {
      range = std::string(" in ") + (s.min_open ? "(" : "[") + Show(*s.min) + ", " + Show(*s.max) +
              (s.max_open ? ")" : "]");
    } else if (s.min) {
      range = (s.min_open ? " > " : " >= ") + Show(*s.min);
    } else if (s.max) {
      range = (s.max_open ? " < " : " <= ") + Show(*s.max);
    }
    throw InputError(f.Name() + " must be " +
                     (std::is_floating_point_v<T> ? "a finite number" : "an integer") + range +
                     " (got " + Show(value) + ")");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (s.required && value.empty()) throw InputError(f.Name() + " is required");
  }
}

}  // namespace fields_detail

template <typename T>
inline constexpr bool kHasFields = fields_detail::HasFields<T>::value;
template <typename T>
inline constexpr bool kIsVectorField = fields_detail::IsVector<T>::value;

// Throws InputError naming the flag of the first field outside its declared range. A nested
// struct is checked by its own Check() when it has one (its ranges and the checks between its
// fields), by CheckFields otherwise.
template <typename S>
void CheckFields(const S& o) {
  S::Fields([&](const auto& f) {
    const auto& value = o.*(f.member);
    using T = std::decay_t<decltype(value)>;
    if constexpr (kHasFields<T>) {
      if constexpr (fields_detail::HasCheck<T>::value) {
        value.Check();
      } else {
        CheckFields(value);
      }
    } else {
      fields_detail::CheckValue(f, value);
    }
  });
}

template <typename T>
nlohmann::json FieldValueToJson(const T& value) {
  if constexpr (kIsDescribedEnum<T>) {
    return EnumName(value);
  } else {
    return value;
  }
}

// The recorded fields as a JSON object (enums by name, nested structs as objects).
template <typename S>
nlohmann::json FieldsToJson(const S& o) {
  nlohmann::json j = nlohmann::json::object();
  S::Fields([&](const auto& f) {
    if (!f.spec.recorded) return;
    const auto& value = o.*(f.member);
    using T = std::decay_t<decltype(value)>;
    if constexpr (kHasFields<T>) {
      if (f.spec.inline_fields) {
        j.update(FieldsToJson(value));
      } else {
        j[f.key] = FieldsToJson(value);
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      j[f.key] =
          f.spec.null_when_empty && value.empty() ? nlohmann::json(nullptr) : nlohmann::json(value);
    } else {
      j[f.key] = FieldValueToJson(value);
    }
  });
  return j;
}

// Reads the recorded fields `j` holds into `*o`; a missing one takes its Legacy() value when it
// declares one and keeps its current value otherwise (a Required() one is an error). A nested
// struct reads its object the same way. Throws InputError naming `source` and the key for a
// value of the wrong type.
template <typename S>
void ReadFields(const nlohmann::json& j, S* o, const std::string& source) {
  if (!j.is_object()) throw InputError(source, 0, "the recorded options are not a JSON object");
  S::Fields([&](const auto& f) {
    if (!f.spec.recorded) return;
    auto& value = o->*(f.member);
    using T = std::decay_t<decltype(value)>;
    if constexpr (kHasFields<T>) {
      if (f.spec.inline_fields) return ReadFields(j, &value, source);
    }
    if (!j.contains(f.key)) {
      if (f.spec.required)
        throw InputError(source, 0, std::string("the recorded options lack \"") + f.key + "\"");
      if (f.legacy) value = *f.legacy;
      return;
    }
    const nlohmann::json& v = j.at(f.key);
    if constexpr (std::is_same_v<T, std::string>) {
      if (f.spec.null_when_empty && v.is_null()) return value.clear();
    }
    if constexpr (kHasFields<T>) {
      ReadFields(v, &value, source);
    } else if constexpr (kIsDescribedEnum<T>) {
      const std::optional<T> e =
          v.is_string() ? EnumFromName<T>(v.get<std::string>()) : std::nullopt;
      if (!e) {
        throw InputError(source, 0,
                         std::string("option \"") + f.key + "\" must be " + EnumNameList<T>() +
                             " (got " + v.dump() + ")");
      }
      value = *e;
    } else {
      const bool ok = std::is_same_v<T, bool>             ? v.is_boolean()
                      : std::is_same_v<T, std::string>    ? v.is_string()
                      : std::is_floating_point_v<T>       ? v.is_number()
                      : std::is_unsigned_v<T>             ? v.is_number_unsigned()
                      : std::is_integral_v<T>             ? v.is_number_integer()
                      : fields_detail::IsVector<T>::value ? v.is_array()
                                                          : true;
      const std::string wrong = std::string("option \"") + f.key + "\" has the wrong type";
      if (!ok) throw InputError(source, 0, wrong);
      try {
        value = v.get<T>();
      } catch (const nlohmann::json::exception&) {
        throw InputError(source, 0, wrong);
      }
    }
  });
}

// Copies the PerInvocation() fields of `from` over `*to` (a resumed run's record and the
// settings of the command that resumes it).
template <typename S>
void CopyPerInvocationFields(const S& from, S* to) {
  S::Fields([&](const auto& f) {
    using T = std::decay_t<decltype(from.*(f.member))>;
    if constexpr (kHasFields<T>) {
      CopyPerInvocationFields(from.*(f.member), &(to->*(f.member)));
    } else if (f.spec.per_invocation) {
      to->*(f.member) = from.*(f.member);
    }
  });
}

}  // namespace idvo
