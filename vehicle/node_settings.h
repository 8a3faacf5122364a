// The settings of a node spec (vehicle/node_spec.h), each declared once: its key in the spec
// file, its command-line flag, what it means and which values it takes. The spec's reader,
// writer and validator (node_spec.cc) and the flags of `v2v node`, `v2v fleet`, `v2v stress`,
// `v2v eval` and `v2v bench vehicle` (cli/setting_options.h) are all made from these lists,
// so a key, a flag, its help and its valid range cannot drift apart.
//
// Each list binds to the struct it is made from: the pointers are that object's fields, so
// a list is used while its object lives.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "aggregation/method.h"
#include "core/status.h"

namespace v2v::vehicle {

struct PipelineSpec;
struct LinkSpec;
struct NodeSpec;

struct NodeSetting {
  using Field = std::variant<bool*, int*, uint32_t*, uint64_t*, int64_t*, double*, std::string*, std::vector<uint32_t>*>;
  enum class Values { kAny, kRange, kOneOf, kRos2Topic };

  const char* key;   // in the spec file
  const char* flag;  // e.g. "--window-ms"; nullptr: spec file only
  std::string help;
  Field field;
  Values values = Values::kAny;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();  // kRange
  std::vector<std::string> one_of;                                                                     // kOneOf
  // A number that means "not set" (the link's optional overrides) or, for a topic, that the
  // empty string means "none": such a value passes unchecked and the CLI shows no default.
  bool has_unset = false;
  double unset = 0;
  // A path that must exist when given on the command line (a spec file's paths are opened,
  // and their errors reported, by the node).
  enum class Path { kAny, kExistingFile, kExistingDirectory } path = Path::kAny;

  NodeSetting(const char* key, const char* flag, std::string help, Field field);
  NodeSetting& Range(double lo, double hi);
  NodeSetting& OneOf(std::vector<std::string> values);
  NodeSetting& Ros2Topic();
  NodeSetting& Unset(double value);  // numbers
  NodeSetting& EmptyIsNone();        // strings
  NodeSetting& Exists(Path kind);

  bool IsUnset() const;  // holds its "not set" value
  // "" or why the field's value is not valid ("KEY must be in [lo, hi], got v"), `prefix`
  // before the key ("link.").
  std::string Error(const std::string& prefix) const;
};

// The models and method settings (aggregation/method.h) of every command that runs methods.
std::vector<NodeSetting> MethodSettings(aggregation::MethodOptions& o);
// "pipeline": the method, its settings (MethodSettings), trigger sync, torch threads.
std::vector<NodeSetting> PipelineSettings(PipelineSpec& p);
// "link": the radio link and the fusion window.
std::vector<NodeSetting> LinkSettings(LinkSpec& l);
// The spec's top-level keys (not its "pipeline" and "link" objects).
std::vector<NodeSetting> TopLevelSettings(NodeSpec& s);

// The settings of `all` whose keys are in `keys` (in `all`'s order), or not in them.
std::vector<NodeSetting> OnlySettings(std::vector<NodeSetting> all, std::initializer_list<const char*> keys);
std::vector<NodeSetting> WithoutSettings(std::vector<NodeSetting> all, std::initializer_list<const char*> keys);

}  // namespace v2v::vehicle
