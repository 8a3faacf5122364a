#include "core/setting_json.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <set>
#include <type_traits>
#include <variant>

namespace v2v {
namespace {

using nlohmann::json;

// One value of the expected JSON type; integers must be integers and fit.
template <typename T>
bool ReadValue(const json& v, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) return false;
    out = v.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) return false;
    out = v.get<T>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) return false;
    if (std::is_unsigned_v<T> && !v.is_number_unsigned()) return false;
    if (v.is_number_unsigned() ? v.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<T>::max())
                               : (v.get<int64_t>() < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
                                  v.get<int64_t>() > static_cast<int64_t>(std::numeric_limits<T>::max())))
      return false;
    out = v.get<T>();
  } else {  // a std::vector of one of the above
    if (!v.is_array()) return false;
    T values;
    for (const json& e : v) {
      typename T::value_type x{};
      if (!ReadValue(e, x)) return false;
      values.push_back(x);
    }
    out = std::move(values);
  }
  return true;
}

// What a field of type T takes, for "KEY must be ..." messages.
template <typename T>
std::string Expected() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_integral_v<T>)
    return std::string(std::is_unsigned_v<T> ? "a non-negative integer" : "an integer") + " (" +
           std::to_string(std::numeric_limits<T>::digits + (std::is_signed_v<T> ? 1 : 0)) + " bits)";
  else return "a list, each " + Expected<typename T::value_type>();
}

}  // namespace

nlohmann::ordered_json SettingsToJson(const std::vector<Setting>& settings) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const Setting& s : settings) std::visit([&](auto* field) { j[s.key] = *field; }, s.field);
  return j;
}

Status ReadSettings(const json& obj, const std::string& what, const std::string& where, const std::vector<Setting>& settings,
                    const std::vector<std::string>& nested) {
  if (!obj.is_object())
    return InvalidArgumentError(what + ": " + (where.empty() ? "the spec" : where.substr(0, where.size() - 1)) + " must be an object");
  std::set<std::string> known(nested.begin(), nested.end());
  for (const Setting& s : settings) {
    known.insert(s.key);
    auto it = obj.find(s.key);
    if (it == obj.end()) continue;
    std::string expected;
    std::visit(
        [&](auto* field) {
          if (!ReadValue(*it, *field)) expected = Expected<std::remove_pointer_t<decltype(field)>>();
        },
        s.field);
    if (!expected.empty()) return InvalidArgumentError(what + ": " + where + s.key + " must be " + expected + ", got " + it->dump());
  }
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (known.count(it.key()) == 0) return InvalidArgumentError(what + ": unknown key " + where + it.key());
  return Status::Ok();
}

std::string FirstSettingError(const std::vector<SettingGroup>& groups) {
  for (const SettingGroup& g : groups) {
    std::string e = FirstSettingError(g.settings, g.name.empty() ? "" : g.name + ".");
    if (!e.empty()) return e;
  }
  return "";
}

nlohmann::ordered_json SettingGroupsToJson(const std::vector<SettingGroup>& groups) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const SettingGroup& g : groups) {
    nlohmann::ordered_json o = SettingsToJson(g.settings);
    if (g.name.empty()) {
      for (auto it = o.begin(); it != o.end(); ++it) j[it.key()] = it.value();
    } else {
      j[g.name] = std::move(o);
    }
  }
  return j;
}

Status ReadSettingGroups(const std::string& text, const std::string& what, const std::vector<SettingGroup>& groups) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError(what + ": not JSON");
  std::vector<std::string> nested;
  for (const SettingGroup& g : groups)
    if (!g.name.empty()) nested.push_back(g.name);
  for (const SettingGroup& g : groups) {
    if (g.name.empty()) {
      V2V_RETURN_IF_ERROR(ReadSettings(j, what, "", g.settings, nested));
    } else if (j.is_object() && j.contains(g.name)) {
      V2V_RETURN_IF_ERROR(ReadSettings(j[g.name], what, g.name + ".", g.settings));
    }
  }
  return Status::Ok();
}

}  // namespace v2v
