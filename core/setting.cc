#include "core/setting.h"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <type_traits>
#include <utility>

namespace v2v {

Setting::Setting(const char* key_in, const char* flag_in, std::string help_in, Field field_in)
    : key(key_in), flag(flag_in), help(std::move(help_in)), field(field_in) {}

Setting& Setting::Range(double lo_in, double hi_in) {
  values = Values::kRange;
  lo = lo_in;
  hi = hi_in;
  return *this;
}

Setting& Setting::OneOf(std::vector<std::string> v) {
  values = Values::kOneOf;
  one_of = std::move(v);
  return *this;
}

Setting& Setting::Checked(StringCheck c) {
  values = Values::kChecked;
  check = c;
  return *this;
}

Setting& Setting::Unset(double value) {
  has_unset = true;
  unset = value;
  return *this;
}

Setting& Setting::EmptyIsNone() {
  has_unset = true;
  return *this;
}

Setting& Setting::Exists(Path kind) {
  path = kind;
  return *this;
}

namespace {

// The field as a number (false for strings, flags and lists).
bool NumberOf(const Setting::Field& f, double* out) {
  return std::visit(
      [out](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
          *out = static_cast<double>(*p);
          return true;
        }
        return false;
      },
      f);
}

bool Listed(const char* key, std::initializer_list<const char*> keys) {
  return std::any_of(keys.begin(), keys.end(), [key](const char* k) { return std::strcmp(k, key) == 0; });
}

}  // namespace

bool Setting::IsUnset() const {
  if (!has_unset) return false;
  if (auto* s = std::get_if<std::string*>(&field)) return (*s)->empty();
  double v = 0;
  return NumberOf(field, &v) && v == unset;
}

std::string Setting::Error(const std::string& prefix) const {
  if (IsUnset()) return "";
  const std::string name = prefix + key;
  double v = 0;
  switch (values) {
    case Values::kAny:
      return "";
    case Values::kRange: {
      std::vector<double> numbers;
      if (auto* list = std::get_if<std::vector<double>*>(&field)) numbers = **list;
      else if (NumberOf(field, &v)) numbers = {v};
      for (double x : numbers) {
        if (x >= lo && x <= hi) continue;
        std::ostringstream s;
        s << name << " must be in [" << lo << ", " << hi << "], got " << x;
        return s.str();
      }
      return "";
    }
    case Values::kOneOf: {
      std::vector<std::string> values;
      if (auto* list = std::get_if<std::vector<std::string>*>(&field)) values = **list;
      else values = {*std::get<std::string*>(field)};
      for (const std::string& value : values) {
        if (std::find(one_of.begin(), one_of.end(), value) != one_of.end()) continue;
        std::string names;
        for (const std::string& o : one_of) names += (names.empty() ? "" : ", ") + o;
        return name + " must be one of " + names + ", got '" + value + "'";
      }
      return "";
    }
    case Values::kChecked: {
      const std::string e = check(*std::get<std::string*>(field));
      return e.empty() ? "" : name + ": " + e;
    }
  }
  return "";
}

std::string FirstSettingError(const std::vector<Setting>& settings, const std::string& prefix) {
  for (const Setting& s : settings) {
    std::string e = s.Error(prefix);
    if (!e.empty()) return e;
  }
  return "";
}

std::vector<Setting> OnlySettings(std::vector<Setting> all, std::initializer_list<const char*> keys) {
  all.erase(std::remove_if(all.begin(), all.end(), [&](const Setting& s) { return !Listed(s.key, keys); }), all.end());
  return all;
}

std::vector<Setting> WithoutSettings(std::vector<Setting> all, std::initializer_list<const char*> keys) {
  all.erase(std::remove_if(all.begin(), all.end(), [&](const Setting& s) { return Listed(s.key, keys); }), all.end());
  return all;
}

std::vector<Setting> JoinSettings(std::vector<Setting> a, std::vector<Setting> b) {
  for (Setting& s : b) a.push_back(std::move(s));
  return a;
}

}  // namespace v2v
