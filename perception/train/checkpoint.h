// Training checkpoints shared by every stage: module parameters + optimiser state + step in
// one torch archive, written atomically (never half-written), so a stopped run resumes
// exactly. Torch in this header: include only from training .cc files.
#pragma once

#include <torch/torch.h>

#include <string>

#include "core/status.h"

namespace v2v::perception {

Status SaveCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, int step, const std::string& path);
// Returns the step the checkpoint was written at; net and opt are restored.
StatusOr<int> LoadCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, const std::string& path);

}  // namespace v2v::perception
