// Settings (core/setting.h) as a JSON object: what spec files and reports hold. Every key of
// the list is written; reading takes the keys it finds, keeps the defaults of the others and
// refuses unknown keys and values of the wrong type (an integer must be an integer that fits).
#pragma once

#include <initializer_list>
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
                    const std::vector<Setting>& settings, std::initializer_list<const char*> nested = {});

}  // namespace v2v
