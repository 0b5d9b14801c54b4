#pragma once

// The command-line flags (and so the TOML config keys) of an options struct, derived from its
// field declarations (common/fields.h): one flag per field that has one, with its help, unit,
// default, the valid names of an enum (CLI::IsMember) and `required`. With a SettingOverlay,
// every flag given refines a preset applied after parsing (cli/setting_overlay.h).

#include "cli/setting_overlay.h"
#include "common/enum_names.h"
#include "common/fields.h"

#include <CLI/CLI.hpp>

#include <string>
#include <type_traits>
#include <vector>

namespace idvo::cli {

namespace field_flags_detail {

// Binds the fields of the struct `S` that `access(root)` reaches.
template <typename S, typename Root, typename Access>
void Bind(CLI::App* cmd, Root* root, SettingOverlay<Root>* overlay, Access access) {
  S::Fields([&](const auto& f) {
    const auto member = f.member;
    auto reach = [ access, member ](auto& r) -> auto& { return access(r).*member; };
    using T = std::decay_t<decltype(reach(*root))>;
    if constexpr (kHasFields<T>) {
      Bind<T>(cmd, root, overlay, reach);
    } else {
      if (!f.spec.has_flag) return;
      T& field = reach(*root);
      const std::string flag = f.Name();
      std::string help = f.spec.help;
      if (!f.spec.unit.empty()) help += " [" + f.spec.unit + "]";
      CLI::Option* option = nullptr;
      if constexpr (std::is_same_v<T, bool>) {
        if (f.spec.negated) {
          option = cmd->add_flag_callback(
              flag, [&field] { field = false; }, help);
        } else {
          option = cmd->add_flag(flag, field, help);
        }
      } else if constexpr (kIsDescribedEnum<T>) {
        option = cmd->add_option_function<std::string>(
                        flag, [&field](const std::string& name) { field = *EnumFromName<T>(name); },
                        help)
                     ->check(CLI::IsMember(EnumNames<T>()))
                     ->default_str(EnumName(field));
      } else if constexpr (kIsVectorField<T>) {
        option = cmd->add_option(flag, field, help)->delimiter(',')->capture_default_str();
      } else {
        option = cmd->add_option(flag, field, help)->capture_default_str();
      }
      if (f.spec.required) option->required();
      if (f.spec.hidden) option->group("");
      if (overlay != nullptr) overlay->Add(option, reach);
    }
  });
}

}  // namespace field_flags_detail

// Adds a flag to `cmd` for every field of `*options` (nested structs included) that declares
// one, bound to that field; with `overlay`, each is registered so that, given, it overrides a
// preset applied later (SettingOverlay::Apply).
template <typename Root>
void AddFieldFlags(CLI::App* cmd, Root* options, SettingOverlay<Root>* overlay = nullptr) {
  auto identity = [](auto& r) -> auto& { return r; };
  field_flags_detail::Bind<Root>(cmd, options, overlay, identity);
}

}  // namespace idvo::cli
