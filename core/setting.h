// A setting of a command or a spec file, declared once: its key in JSON files, its
// command-line flag, what it means and which values it takes. Spec readers and writers
// (core/setting_json.h), validators and the CLI's flags (cli/setting_options.h) are all made
// from one list of these, so a key, a flag, its help and its valid range cannot drift apart.
//
// A list binds to the object it is made from: the pointers are that object's fields, so a
// list is used while its object lives.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace v2v {

struct Setting {
  // Lists: a range applies to each number of a std::vector<double>, one-of to each string of
  // a std::vector<std::string>.
  using Field = std::variant<bool*, int*, uint32_t*, uint64_t*, int64_t*, float*, double*, std::string*, std::vector<uint32_t>*,
                             std::vector<double>*, std::vector<std::string>*>;
  enum class Values { kAny, kRange, kOneOf, kChecked };
  // "" or why `value` is not valid (Values::kChecked strings).
  using StringCheck = std::string (*)(const std::string& value);

  const char* key;   // in JSON files
  const char* flag;  // e.g. "--window-ms"; nullptr: files only
  std::string help;
  Field field;
  Values values = Values::kAny;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();  // kRange
  std::vector<std::string> one_of;                                                                     // kOneOf
  StringCheck check = nullptr;                                                                         // kChecked
  // A number that means "not set" (e.g. the link's optional overrides) or, for a string,
  // that the empty string means "none": such a value passes unchecked and the CLI shows no
  // default.
  bool has_unset = false;
  double unset = 0;
  // A path that must exist when given on the command line (a file's paths are opened, and
  // their errors reported, by whoever uses them).
  enum class Path { kAny, kExistingFile, kExistingDirectory } path = Path::kAny;

  Setting(const char* key, const char* flag, std::string help, Field field);
  Setting& Range(double lo, double hi);
  Setting& OneOf(std::vector<std::string> values);
  Setting& Checked(StringCheck check);  // strings
  Setting& Unset(double value);         // numbers
  Setting& EmptyIsNone();               // strings
  Setting& Exists(Path kind);

  bool IsUnset() const;  // holds its "not set" value
  // "" or why the field's value is not valid ("KEY must be in [lo, hi], got v"), `prefix`
  // before the key ("link.").
  std::string Error(const std::string& prefix) const;
};

// The first error of `settings` ("" if none), each key after `prefix`.
std::string FirstSettingError(const std::vector<Setting>& settings, const std::string& prefix = "");

// The settings of `all` whose keys are in `keys` (in `all`'s order), or not in them.
std::vector<Setting> OnlySettings(std::vector<Setting> all, std::initializer_list<const char*> keys);
std::vector<Setting> WithoutSettings(std::vector<Setting> all, std::initializer_list<const char*> keys);
// `a` then `b`.
std::vector<Setting> JoinSettings(std::vector<Setting> a, std::vector<Setting> b);

}  // namespace v2v
