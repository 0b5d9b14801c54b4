#pragma once

// The command-line flags (and so the TOML config keys) of an options struct, derived from its
// field declarations (common/fields.h): one flag per field that has one, with its help, unit,
// default, the valid names of an enum (CLI::IsMember) and `required`. With a SettingOverlay,
// every flag given refines a preset applied after parsing (cli/setting_overlay.h).

#include "cli/setting_overlay.h"
#include "common/enum_names.h"
#include "common/fields.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace idvo::cli {

// Which flags to add: given the flag and its group, true to add it (empty: all).
using FlagFilter = std::function<bool(const std::string& flag, const std::string& group)>;

namespace field_flags_detail {

// Replaces an alias of an enum value by its name before the names are checked, so that --help
// lists the names only and an alias is still accepted (IDVO_ENUM_ALIASES).
template <typename E>
CLI::Validator AliasToName() {
  return CLI::Validator(
      [](std::string& text) {
        if (const std::optional<E> value = EnumFromName<E>(text)) text = EnumName(*value);
        return std::string();
      },
      "");
}

// Binds the fields of the struct `S` that `access(root)` reaches; `group` is their group in
// --help unless a field names its own.
template <typename S, typename Root, typename Access>
void Bind(CLI::App* cmd, Root* root, SettingOverlay<Root>* overlay, Access access,
          const FlagFilter& keep, const std::string& group) {
  S::Fields([&](const auto& f) {
    const auto member = f.member;
    auto reach = [ access, member ](auto& r) -> auto& { return access(r).*member; };
    using T = std::decay_t<decltype(reach(*root))>;
    const std::string& field_group = f.spec.group.empty() ? group : f.spec.group;
    if constexpr (kHasFields<T>) {
      Bind<T>(cmd, root, overlay, reach, keep, field_group);
    } else {
      if (!f.spec.has_flag || (keep && !keep(f.Name(), field_group))) return;
      T& field = reach(*root);
      const std::string flag = f.FlagNames();
      std::string help = f.spec.help;
      if (!f.spec.unit.empty()) help += " [" + f.spec.unit + "]";
      CLI::Option* option = nullptr;
      if (f.switch_to) {
        option = cmd->add_flag_callback(
            flag, [&field, value = *f.switch_to] { field = value; }, help);
      } else if constexpr (std::is_same_v<T, bool>) {
        if (f.spec.yes_no) {
          option = cmd->add_option_function<std::string>(
                          flag, [&field](const std::string& v) { field = v == "yes"; }, help)
                       ->check(CLI::IsMember({"yes", "no"}))
                       ->default_str(field ? "yes" : "no");
        } else if (f.spec.negated) {
          option = cmd->add_flag_callback(
              flag, [&field] { field = false; }, help);
        } else {
          option = cmd->add_flag(flag, field, help);
        }
      } else if constexpr (kIsDescribedEnum<T>) {
        option = cmd->add_option_function<std::string>(
                        flag, [&field](const std::string& name) { field = *EnumFromName<T>(name); },
                        help)
                     ->transform(AliasToName<T>())
                     ->check(CLI::IsMember(EnumNames<T>()))
                     ->default_str(EnumName(field));
      } else if constexpr (kIsVectorField<T>) {
        option = cmd->add_option(flag, field, help);
        if (!f.spec.repeated) option->delimiter(',');
        if (!field.empty()) option->capture_default_str();
      } else {
        option = cmd->add_option(flag, field, help)->capture_default_str();
      }
      if (f.spec.required) option->required();
      if (!field_group.empty()) option->group(field_group);
      if (f.spec.hidden) option->group("");
      if (overlay != nullptr) overlay->Add(option, reach);
    }
  });
}

}  // namespace field_flags_detail

// Adds a flag to `cmd` for every field of `*options` (nested structs included) that declares
// one and `keep` keeps, bound to that field; with `overlay`, each is registered so that, given,
// it overrides a preset applied later (SettingOverlay::Apply).
template <typename Root>
void AddFieldFlags(CLI::App* cmd, Root* options, SettingOverlay<Root>* overlay = nullptr,
                   const FlagFilter& keep = {}) {
  auto identity = [](auto& r) -> auto& { return r; };
  field_flags_detail::Bind<Root>(cmd, options, overlay, identity, keep, std::string());
}

}  // namespace idvo::cli
