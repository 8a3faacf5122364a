// The models and method settings (aggregation/method.h) of every command that runs methods,
// declared once (core/setting.h): the node spec's pipeline, `v2v eval`, `v2v bench vehicle`.
#pragma once

#include <vector>

#include "aggregation/method.h"
#include "core/setting.h"

namespace v2v::aggregation {

std::vector<Setting> MethodSettings(MethodOptions& o);

}  // namespace v2v::aggregation
