#pragma once

// Walks the recorded leaf fields of an options struct (common/fields.h) and perturbs one of
// them, so that a test can check that a hand-written rendering of the settings (the one-line
// settings record of the Markdown and CSV files) shows every recorded setting.

#include "common/enum_names.h"
#include "common/fields.h"

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace idvo::testing {

// A value different from `*v`.
template <typename T>
void Perturb(T* v) {
  if constexpr (std::is_same_v<T, bool>) {
    *v = !*v;
  } else if constexpr (kIsDescribedEnum<T>) {
    const auto& entries = EnumEntries<T>();
    for (size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].value == *v) {
        *v = entries[(i + 1) % entries.size()].value;
        return;
      }
    }
  } else if constexpr (std::is_arithmetic_v<T>) {
    *v = static_cast<T>(*v * 2 + 3);
  } else if constexpr (std::is_same_v<T, std::string>) {
    *v += "perturbed";
  } else if constexpr (kIsVectorField<T>) {
    v->push_back(v->empty() ? typename T::value_type{} : v->back());
  }
}

// Calls `fn(key)` for every recorded leaf field of `*o` (nested keys joined by '.', inline
// structs without their own key); with `perturb_index`, perturbs the leaf of that index.
template <typename S>
void VisitRecordedLeaves(S* o, const std::string& prefix, int* index, int perturb_index,
                         const std::function<void(const std::string&)>& fn) {
  S::Fields([&](const auto& f) {
    if (!f.spec.recorded) return;
    auto& value = o->*(f.member);
    using T = std::decay_t<decltype(value)>;
    if constexpr (kHasFields<T>) {
      VisitRecordedLeaves(&value, f.spec.inline_fields ? prefix : prefix + f.key + ".", index,
                          perturb_index, fn);
    } else {
      if (*index == perturb_index) Perturb(&value);
      fn(prefix + f.key);
      ++*index;
    }
  });
}

// The keys of the recorded leaves whose change does not change `render(options)`.
template <typename S, typename Render>
std::vector<std::string> KeysNotRendered(const S& defaults, Render render) {
  std::vector<std::string> keys;
  int count = 0;
  S probe = defaults;
  VisitRecordedLeaves(&probe, "", &count, -1, [&](const std::string& key) { keys.push_back(key); });
  std::vector<std::string> missing;
  const std::string base = render(defaults);
  for (int i = 0; i < count; ++i) {
    S changed = defaults;
    int index = 0;
    VisitRecordedLeaves(&changed, "", &index, i, [](const std::string&) {});
    if (render(changed) == base) missing.push_back(keys[static_cast<size_t>(i)]);
  }
  return missing;
}

}  // namespace idvo::testing
