#include "cli/setting_options.h"

#include <string>
#include <type_traits>
#include <variant>

#include "vehicle/node_spec.h"

namespace v2v::cli {

void AddSettingOptions(CLI::App* cmd, const std::vector<vehicle::NodeSetting>& settings) {
  using vehicle::NodeSetting;
  for (const NodeSetting& s : settings) {
    if (s.flag == nullptr) continue;
    CLI::Option* opt = std::visit(
        [&](auto* field) -> CLI::Option* {
          using T = std::remove_pointer_t<decltype(field)>;
          if constexpr (std::is_same_v<T, bool>) {
            return cmd->add_flag(s.flag, *field, s.help);
          } else if constexpr (std::is_same_v<T, std::vector<uint32_t>>) {  // "1,4,7"
            return cmd->add_option_function<std::string>(
                s.flag,
                [field, flag = std::string(s.flag)](const std::string& text) {
                  auto ids = vehicle::ParseVehicleIds(text);
                  if (!ids.ok()) throw CommandError(ids.status().message() + " in " + flag);
                  *field = *ids;
                },
                s.help);
          } else {
            return cmd->add_option(s.flag, *field, s.help);
          }
        },
        s.field);
    if (!s.has_unset && !std::holds_alternative<bool*>(s.field) && !std::holds_alternative<std::vector<uint32_t>*>(s.field))
      opt->capture_default_str();
    if (s.path == NodeSetting::Path::kExistingFile) opt->check(CLI::ExistingFile);
    if (s.path == NodeSetting::Path::kExistingDirectory) opt->check(CLI::ExistingDirectory);
    switch (s.values) {
      case NodeSetting::Values::kAny:
        break;
      case NodeSetting::Values::kRange:
        opt->check(CLI::Range(s.lo, s.hi));
        break;
      case NodeSetting::Values::kOneOf:
        opt->check(CLI::IsMember(s.one_of));
        break;
      case NodeSetting::Values::kRos2Topic:
        opt->check([](const std::string& name) { return vehicle::Ros2TopicNameError(name); });
        break;
    }
  }
}

}  // namespace v2v::cli
