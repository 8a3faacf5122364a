// The settings of an offline evaluation of the fusion methods (FusionEvalOptions,
// aggregation/train/fusion_eval.h), each declared once (core/setting.h): `v2v eval`'s flags
// are made from them and every evaluation's JSON records them under "options".
#pragma once

#include <vector>

#include "aggregation/train/fusion_eval.h"
#include "core/setting.h"

namespace v2v::aggregation {

// The scenario's settings (SDV share, senders, delay, pose noise) and the bootstrap's.
std::vector<Setting> FusionScenarioSettings(FusionEvalOptions& o);
// All of them: the frames (snippets, stride, seed, threads), the scenario's and the methods'
// (aggregation/method_settings.h). The split and the method list are not settings.
std::vector<Setting> FusionEvalSettings(FusionEvalOptions& o);

}  // namespace v2v::aggregation
