// The settings of `v2v train` (a TrainStageRequest, aggregation/train/train_stage.h), each
// declared once (core/setting.h): the CLI's flags are made from them and every run records
// them in OUT/train_request.json, so a model directory says how its weights were trained.
#pragma once

#include <vector>

#include "aggregation/train/train_stage.h"
#include "core/setting.h"

namespace v2v::aggregation {

// The shared run settings, the codec stage's and the fusion stages' (flat keys).
std::vector<Setting> TrainStageSettings(TrainStageRequest& r);

}  // namespace v2v::aggregation
