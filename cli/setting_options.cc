#include "cli/setting_options.h"

#include <string>
#include <type_traits>
#include <variant>

#include "vehicle/node_spec.h"  // ParseVehicleIds

namespace v2v::cli {

template <typename T> constexpr bool kIsList = false;  // internal linkage (const)
template <typename T> constexpr bool kIsList<std::vector<T>> = true;

void AddSettingOptions(CLI::App* cmd, const std::vector<Setting>& settings) {
  for (const Setting& s : settings) {
    if (s.flag == nullptr) continue;
    CLI::Option* opt = std::visit(
        [&](auto* field) -> CLI::Option* {
          using T = std::remove_pointer_t<decltype(field)>;
          if constexpr (std::is_same_v<T, bool>) {
            // A setting that defaults to true and is not a "!--no-..." flag takes a value ("--x false").
            if (*field && s.flag[0] != '!') return cmd->add_option(s.flag, *field, s.help);
            return cmd->add_flag(s.flag, *field, s.help);
          } else if constexpr (std::is_same_v<T, std::vector<uint32_t>>) {  // "1,4,7"
            return cmd->add_option_function<std::string>(
                s.flag,
                [field, flag = std::string(s.flag)](const std::string& text) {
                  auto ids = vehicle::ParseVehicleIds(text);
                  if (!ids.ok()) throw CommandError(ids.status().message() + " in " + flag);
                  *field = *ids;
                },
                s.help)
                ->join(',');  // repeated ("--exclude 1 --exclude 2") or a list ("1,2")
          } else if constexpr (kIsList<T>) {  // of numbers or strings
            return cmd->add_option(s.flag, *field, s.help)->delimiter(',');  // "3,6,12" or repeated
          } else {
            return cmd->add_option(s.flag, *field, s.help);
          }
        },
        s.field);
    const bool empty_list = std::visit(
        [](auto* f) { if constexpr (kIsList<std::remove_pointer_t<decltype(f)>>) return f->empty(); else return false; }, s.field);
    const bool plain_flag = std::holds_alternative<bool*>(s.field) && !(*std::get<bool*>(s.field) && s.flag[0] != '!');
    if (!s.has_unset && !plain_flag && !empty_list) opt->capture_default_str();
    if (s.path == Setting::Path::kExistingFile) opt->check(CLI::ExistingFile);
    if (s.path == Setting::Path::kExistingDirectory) opt->check(CLI::ExistingDirectory);
    switch (s.values) {
      case Setting::Values::kAny:
        break;
      case Setting::Values::kRange:
        opt->check(CLI::Range(s.lo, s.hi));
        break;
      case Setting::Values::kOneOf:
        opt->check(CLI::IsMember(s.one_of));
        break;
      case Setting::Values::kChecked:
        opt->check([check = s.check](const std::string& value) { return check(value); });
        break;
    }
  }
}

void RequireOnlySpec(CLI::App* cmd, const GlobalOptions& g, const std::string& spec_file, const std::string& spec_config) {
  for (const CLI::Option* opt : cmd->get_options())
    if (opt->count() > 0 && !opt->check_lname("spec"))
      throw CommandError("--spec takes every setting from " + spec_file + "; drop " + opt->get_name());
  if (!g.config_path.empty() && g.config_path != spec_config)
    throw CommandError("--config " + g.config_path + " differs from the spec's config '" + spec_config + "'");
}

}  // namespace v2v::cli
