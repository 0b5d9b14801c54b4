#pragma once

// What both extension modules share: idvo's errors as Python exceptions, JSON documents as
// dicts, log messages as Python warnings, and keyword arguments bound to the fields of an
// options struct by the same declarations that make the CLI's flags (common/fields.h): a
// keyword is the flag's long name without "--", dashes as underscores (--delta-unit ->
// delta_unit).

#include "common/enum_names.h"
#include "common/error.h"
#include "common/fields.h"

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace idvo::python {

namespace py = pybind11;

// An InputError as the exception a Python user expects: FileNotFoundError when the path it
// names does not exist, ValueError otherwise; the message is the CLI's line. Registered once
// per module; the `owner` (idvo._idvo) defines idvo.SettingError, the others use its.
void RegisterErrors(py::module_& m, bool owner);

// A keyword argument no setting has: idvo.SettingError, a TypeError (what Python raises for
// an unexpected keyword) that is also a ValueError.
class UnknownSetting : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// nlohmann::json -> dict / list / float / int / str / bool / None (invalid UTF-8 replaced, as
// the CLI's JSON writer does).
py::object ToPython(const nlohmann::json& value);

// Runs `work` with the GIL released and idvo's log messages collected; then, holding the
// GIL again, issues each warning as a Python UserWarning and each info line to the `idvo`
// logger. Exceptions from `work` propagate after the messages are issued.
void RunWithoutGil(const std::function<void()>& work);

// The keyword name of a flag: "--delta-unit" -> "delta_unit" ("-o,--out" -> "out").
std::string KeywordOf(const std::string& flag);

// Whether `value` names a file: a str or an os.PathLike.
bool IsPathLike(const py::handle& value);
// str or os.PathLike -> str; a clear TypeError naming `what` otherwise.
std::string PathOf(const py::handle& value, const std::string& what);

namespace detail {

template <typename T>
T Convert(const py::handle& value, const std::string& keyword) {
  const auto wrong = [&](const std::string& expected) {
    return py::type_error(keyword + " must be " + expected + " (got " +
                          std::string(py::str(py::type::of(value).attr("__name__"))) + ")");
  };
  if constexpr (std::is_same_v<T, bool>) {
    if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
    if (py::isinstance<py::str>(value)) {
      const std::string text = value.cast<std::string>();
      if (text == "yes") return true;
      if (text == "no") return false;
    }
    throw wrong("True or False");
  } else if constexpr (kIsDescribedEnum<T>) {
    if (!py::isinstance<py::str>(value)) throw wrong("one of " + EnumNameList<T>());
    const std::string name = value.cast<std::string>();
    const std::optional<T> e = EnumFromName<T>(name);
    if (!e) {
      throw InputError(keyword + " must be one of " + EnumNameList<T>() + " (got \"" + name +
                       "\")");
    }
    return *e;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return PathOf(value, keyword);
  } else if constexpr (std::is_integral_v<T>) {
    if (py::isinstance<py::bool_>(value) || !py::isinstance<py::int_>(value))
      throw wrong("an integer");
    if constexpr (std::is_unsigned_v<T>) {
      if (value.cast<py::int_>() < py::int_(0))
        throw InputError(keyword + " must be an integer >= 0 (got " + std::string(py::str(value)) +
                         ")");
    }
    return value.cast<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (py::isinstance<py::bool_>(value) ||
        !(py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) ||
          py::hasattr(value, "__float__")))
      throw wrong("a number");
    return value.cast<T>();
  } else if constexpr (kIsVectorField<T>) {
    using Item = typename T::value_type;
    T items;
    if constexpr (std::is_same_v<Item, std::string>) {
      if (py::isinstance<py::str>(value)) {  // "09,10" as on the command line
        std::string text = value.cast<std::string>();
        size_t start = 0;
        while (start <= text.size()) {
          const size_t comma = std::min(text.find(',', start), text.size());
          if (comma > start) items.push_back(text.substr(start, comma - start));
          start = comma + 1;
        }
        return items;
      }
    } else {
      if (!py::isinstance<py::str>(value) && !py::isinstance<py::bytes>(value) &&
          !py::hasattr(value, "__iter__")) {
        items.push_back(Convert<Item>(value, keyword));  // one number
        return items;
      }
    }
    if (py::isinstance<py::str>(value) || !py::hasattr(value, "__iter__")) throw wrong("a list");
    for (const py::handle item : value) items.push_back(Convert<Item>(item, keyword));
    return items;
  } else {
    static_assert(sizeof(T) == 0, "a field type without a Python conversion");
  }
}

// Visits the fields of `S` reached by `access(root)`; `visit(keyword, setter)` for every
// field with a flag, where `setter(value)` converts and stores a Python value.
template <typename S, typename Root, typename Access, typename Visit>
void VisitKeywords(Root* root, Access access, Visit&& visit) {
  S::Fields([&](const auto& f) {
    const auto member = f.member;
    auto reach = [ access, member ](auto& r) -> auto& { return access(r).*member; };
    using T = std::decay_t<decltype(reach(*root))>;
    if constexpr (kHasFields<T>) {
      VisitKeywords<T>(root, reach, visit);
    } else {
      if (!f.spec.has_flag || f.spec.hidden) return;
      const std::string keyword = KeywordOf(f.FlagNames());
      T& field = reach(*root);
      const bool negated = f.spec.negated;
      const std::optional<T> switch_to = f.switch_to;
      visit(keyword, std::function<void(const py::handle&)>(
                         [&field, keyword, negated, switch_to](const py::handle& value) {
                           if (switch_to) {  // a flag without a value: True sets it
                             if (Convert<bool>(value, keyword)) field = *switch_to;
                           } else if constexpr (std::is_same_v<T, bool>) {
                             const bool given = Convert<bool>(value, keyword);
                             field = negated ? !given : given;
                           } else {
                             field = Convert<T>(value, keyword);
                           }
                         }));
    }
  });
}

}  // namespace detail

// The keyword names of `Root`'s settings that `keep` keeps, and `extra`, sorted.
template <typename Root>
std::vector<std::string> Keywords(const std::function<bool(const std::string&)>& keep,
                                  const std::vector<std::string>& extra = {}) {
  Root scratch;
  std::vector<std::string> names = extra;
  detail::VisitKeywords<Root>(
      &scratch, [](auto& r) -> auto& { return r; },
      [&](const std::string& keyword, const auto&) {
        if (!keep || keep(keyword)) names.push_back(keyword);
      });
  std::sort(names.begin(), names.end());
  return names;
}

// name -> one-line summary of a list of presets (PosePresets(), DepthPresets()).
template <typename Presets>
py::dict PresetSummaries(const Presets& presets) {
  py::dict out;
  for (const auto& p : presets) out[py::str(p.name)] = p.summary;
  return out;
}

// Stores every keyword of `kwargs` in its field of `*options`; `keep` says which keywords
// this function takes; `extra` handles keywords that are not fields (true when it took it).
// An unknown keyword throws UnknownSetting listing the valid ones.
template <typename Root>
void SetKeywords(Root* options, const py::dict& kwargs,
                 const std::function<bool(const std::string&)>& keep,
                 const std::vector<std::string>& extra_names = {},
                 const std::function<bool(const std::string&, const py::handle&)>& extra = {}) {
  std::map<std::string, std::function<void(const py::handle&)>> setters;
  detail::VisitKeywords<Root>(
      options, [](auto& r) -> auto& { return r; },
      [&](const std::string& keyword, const auto& setter) {
        if (!keep || keep(keyword)) setters.emplace(keyword, setter);
      });
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (extra && extra(name, value)) continue;
    const auto it = setters.find(name);
    if (it == setters.end()) {
      std::vector<std::string> names = extra_names;
      for (const auto& [keyword, setter] : setters) names.push_back(keyword);
      std::sort(names.begin(), names.end());
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw UnknownSetting("unknown setting '" + name + "' (valid: " + list + ")");
    }
    it->second(value);
  }
}

}  // namespace idvo::python
