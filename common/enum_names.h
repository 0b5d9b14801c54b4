#pragma once

// Enums described once. `IDVO_ENUM(Name, (kValue, "name"), ...)` at namespace scope declares
// `enum class Name` and the names of its values; everything else is derived from that one list:
// the name of a value, the value of a name (with a one-line error naming the valid ones), the
// list `--help`, CLI::IsMember, JSON and the schemas use (tests/common/enum_names_test.cc and
// the schema test compare the schemas' `enum` lists with it), and `<<` writes the name. As COLMAP's
// MAKE_ENUM_CLASS, but the names are strings, so that "kitti-devkit" or "4dof" can be a name.
//
//   IDVO_ENUM(Align, (kNone, "none"), (kSe3, "se3"));
//   EnumName(Align::kSe3) == "se3";  ParseEnum<Align>("sim3", "--align") throws
//   "--align must be none or se3 (got \"sim3\")".

#include "common/error.h"

#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace idvo {

template <typename E>
struct EnumEntry {
  E value;
  const char* name;
};

namespace enum_detail {
template <typename E, typename = void>
struct Described : std::false_type {};
// IDVO_ENUM defines `EnumEntriesOf(E)` beside the enum; argument-dependent lookup finds it.
template <typename E>
struct Described<E, std::void_t<decltype(EnumEntriesOf(E{}))>> : std::true_type {};
}  // namespace enum_detail

namespace enum_detail {
template <typename E, typename = void>
struct HasAliases : std::false_type {};
// IDVO_ENUM_ALIASES defines `EnumAliasesOf(E)` beside the enum.
template <typename E>
struct HasAliases<E, std::void_t<decltype(EnumAliasesOf(E{}))>> : std::true_type {};
}  // namespace enum_detail

// True for the enums IDVO_ENUM declared.
template <typename E>
inline constexpr bool kIsDescribedEnum = enum_detail::Described<E>::value;

// Other spellings of values that are accepted on input and never written (IDVO_ENUM_ALIASES),
// e.g. "evo" for "evo-nearest"; empty for an enum without any.
template <typename E>
const std::vector<EnumEntry<E>>& EnumAliases() {
  if constexpr (enum_detail::HasAliases<E>::value) {
    return EnumAliasesOf(E{});
  } else {
    static const std::vector<EnumEntry<E>> none;
    return none;
  }
}

// Every value with its name, in declaration order.
template <typename E>
const std::vector<EnumEntry<E>>& EnumEntries() {
  static_assert(kIsDescribedEnum<E>, "declare the enum with IDVO_ENUM");
  return EnumEntriesOf(E{});
}

template <typename E>
std::string EnumName(E value) {
  for (const auto& e : EnumEntries<E>())
    if (e.value == value) return e.name;
  return "?";  // only a value cast from an integer outside the enum
}

template <typename E>
std::vector<std::string> EnumNames() {
  std::vector<std::string> out;
  for (const auto& e : EnumEntries<E>()) out.emplace_back(e.name);
  return out;
}

// The value of a name or of one of its aliases.
template <typename E>
std::optional<E> EnumFromName(std::string_view name) {
  for (const auto& e : EnumEntries<E>())
    if (name == e.name) return e.value;
  for (const auto& e : EnumAliases<E>())
    if (name == e.name) return e.value;
  return std::nullopt;
}

// "a, b or c" (`last` between the last two).
template <typename E>
std::string EnumNameList(const char* last = " or ") {
  const auto& entries = EnumEntries<E>();
  std::string out;
  for (size_t i = 0; i < entries.size(); ++i) {
    if (i > 0) out += i + 1 == entries.size() ? last : ", ";
    out += entries[i].name;
  }
  return out;
}

// The value of `name`; an InputError "<what> must be a, b or c (got "x")" otherwise.
template <typename E>
E ParseEnum(std::string_view name, const std::string& what) {
  if (const std::optional<E> value = EnumFromName<E>(name)) return *value;
  throw InputError(what + " must be " + EnumNameList<E>() + " (got \"" + std::string(name) + "\")");
}

// As ParseEnum, for names read from files: InputError `unknown <what> "<name>" (expected a, b or
// c)` otherwise (the aliases are accepted and not listed).
template <typename E>
E ParseEnumName(std::string_view name, const std::string& what) {
  if (const std::optional<E> value = EnumFromName<E>(name)) return *value;
  throw InputError("unknown " + what + " \"" + std::string(name) + "\" (expected " +
                   EnumNameList<E>() + ")");
}

}  // namespace idvo

// The preprocessor part: a FOR_EACH over up to 16 (value, "name") pairs.
#define IDVO_ENUM_UNPACK_(...) __VA_ARGS__
#define IDVO_ENUM_VALUE3_(E, value, name) value,
#define IDVO_ENUM_VALUE2_(E, ...) IDVO_ENUM_VALUE3_(E, __VA_ARGS__)
#define IDVO_ENUM_VALUE_(E, pair) IDVO_ENUM_VALUE2_(E, IDVO_ENUM_UNPACK_ pair)
#define IDVO_ENUM_ENTRY3_(E, value, name) ::idvo::EnumEntry<E>{E::value, name},
#define IDVO_ENUM_ENTRY2_(E, ...) IDVO_ENUM_ENTRY3_(E, __VA_ARGS__)
#define IDVO_ENUM_ENTRY_(E, pair) IDVO_ENUM_ENTRY2_(E, IDVO_ENUM_UNPACK_ pair)

#define IDVO_ENUM_FE1_(M, E, x) M(E, x)
#define IDVO_ENUM_FE2_(M, E, x, ...) M(E, x) IDVO_ENUM_FE1_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE3_(M, E, x, ...) M(E, x) IDVO_ENUM_FE2_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE4_(M, E, x, ...) M(E, x) IDVO_ENUM_FE3_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE5_(M, E, x, ...) M(E, x) IDVO_ENUM_FE4_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE6_(M, E, x, ...) M(E, x) IDVO_ENUM_FE5_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE7_(M, E, x, ...) M(E, x) IDVO_ENUM_FE6_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE8_(M, E, x, ...) M(E, x) IDVO_ENUM_FE7_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE9_(M, E, x, ...) M(E, x) IDVO_ENUM_FE8_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE10_(M, E, x, ...) M(E, x) IDVO_ENUM_FE9_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE11_(M, E, x, ...) M(E, x) IDVO_ENUM_FE10_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE12_(M, E, x, ...) M(E, x) IDVO_ENUM_FE11_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE13_(M, E, x, ...) M(E, x) IDVO_ENUM_FE12_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE14_(M, E, x, ...) M(E, x) IDVO_ENUM_FE13_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE15_(M, E, x, ...) M(E, x) IDVO_ENUM_FE14_(M, E, __VA_ARGS__)
#define IDVO_ENUM_FE16_(M, E, x, ...) M(E, x) IDVO_ENUM_FE15_(M, E, __VA_ARGS__)
#define IDVO_ENUM_PICK_(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, _13, _14, _15, _16, \
                        NAME, ...)                                                             \
  NAME
#define IDVO_ENUM_FOR_EACH_(M, E, ...)                                                             \
  IDVO_ENUM_PICK_(__VA_ARGS__, IDVO_ENUM_FE16_, IDVO_ENUM_FE15_, IDVO_ENUM_FE14_, IDVO_ENUM_FE13_, \
                  IDVO_ENUM_FE12_, IDVO_ENUM_FE11_, IDVO_ENUM_FE10_, IDVO_ENUM_FE9_,               \
                  IDVO_ENUM_FE8_, IDVO_ENUM_FE7_, IDVO_ENUM_FE6_, IDVO_ENUM_FE5_, IDVO_ENUM_FE4_,  \
                  IDVO_ENUM_FE3_, IDVO_ENUM_FE2_, IDVO_ENUM_FE1_)                                  \
  (M, E, __VA_ARGS__)

// NOLINTBEGIN(bugprone-macro-parentheses)
#define IDVO_ENUM(Name, ...)                                                    \
  enum class Name { IDVO_ENUM_FOR_EACH_(IDVO_ENUM_VALUE_, Name, __VA_ARGS__) }; \
  inline const std::vector<::idvo::EnumEntry<Name>>& EnumEntriesOf(Name) {      \
    static const std::vector<::idvo::EnumEntry<Name>> entries = {               \
        IDVO_ENUM_FOR_EACH_(IDVO_ENUM_ENTRY_, Name, __VA_ARGS__)};              \
    return entries;                                                             \
  }                                                                             \
  inline std::ostream& operator<<(std::ostream& out, Name value) {              \
    return out << ::idvo::EnumName(value);                                      \
  }                                                                             \
  static_assert(true, "IDVO_ENUM ends with a semicolon")

// Other spellings of an IDVO_ENUM's values, accepted wherever a name is read and never written:
// `IDVO_ENUM_ALIASES(Align, (kYaw, "posyaw"));` beside the enum.
#define IDVO_ENUM_ALIASES(Name, ...)                                       \
  inline const std::vector<::idvo::EnumEntry<Name>>& EnumAliasesOf(Name) { \
    static const std::vector<::idvo::EnumEntry<Name>> aliases = {          \
        IDVO_ENUM_FOR_EACH_(IDVO_ENUM_ENTRY_, Name, __VA_ARGS__)};         \
    return aliases;                                                        \
  }                                                                        \
  static_assert(true, "IDVO_ENUM_ALIASES ends with a semicolon")
// NOLINTEND(bugprone-macro-parentheses)
