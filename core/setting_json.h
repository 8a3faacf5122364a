// Settings (core/setting.h) as a JSON object: what spec files and reports hold. Every key of
// the list is written; reading takes the keys it finds, keeps the defaults of the others and
// refuses unknown keys and values of the wrong type (an integer must be an integer that fits).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/setting.h"
#include "core/status.h"

namespace v2v {

nlohmann::ordered_json SettingsToJson(const std::vector<Setting>& settings);

// Reads the keys of `obj` that `settings` name into their fields. Errors name `what` (e.g.
// "node spec") and the key after `where` ("link."); `nested` are further keys of `obj` that
// the caller reads (sub-objects), not unknown. Values are not range-checked here (the
// caller validates the whole spec: FirstSettingError).
Status ReadSettings(const nlohmann::json& obj, const std::string& what, const std::string& where,
                    const std::vector<Setting>& settings, const std::vector<std::string>& nested = {});

// A spec file's settings: its top level's (name "") and named sub-objects' ("pipeline").
struct SettingGroup {
  std::string name;
  std::vector<Setting> settings;
};
// The first error of any group, its key after "NAME." ("" if none).
std::string FirstSettingError(const std::vector<SettingGroup>& groups);
nlohmann::ordered_json SettingGroupsToJson(const std::vector<SettingGroup>& groups);
// Parses `text` and reads each group (a sub-object may be missing: its defaults stay);
// errors name `what` ("node spec"). Values are not checked here (FirstSettingError).
Status ReadSettingGroups(const std::string& text, const std::string& what, const std::vector<SettingGroup>& groups);

}  // namespace v2v
