// The settings of a node spec (vehicle/node_spec.h), each declared once (core/setting.h):
// its key in the spec file, its command-line flag, what it means and which values it takes.
// The spec's reader, writer and validator (node_spec.cc) and the flags of `v2v node`,
// `v2v fleet`, `v2v stress` and `v2v bench vehicle` (cli/setting_options.h) are all made
// from these lists.
#pragma once

#include <vector>

#include "core/setting.h"

namespace v2v::vehicle {

struct PipelineSpec;
struct LinkSpec;
struct NodeSpec;

// "pipeline": the method, its settings (aggregation/method_settings.h), trigger sync, torch threads.
std::vector<Setting> PipelineSettings(PipelineSpec& p);
// "link": the radio link and the fusion window.
std::vector<Setting> LinkSettings(LinkSpec& l);
// The spec's top-level keys (not its "pipeline" and "link" objects).
std::vector<Setting> TopLevelSettings(NodeSpec& s);

}  // namespace v2v::vehicle
