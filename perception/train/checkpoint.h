// Training checkpoints shared by every stage: module parameters + optimiser state + step in
// one torch archive, written atomically (never half-written), so a stopped run resumes
// exactly. Torch in this header: include only from training .cc files.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <string>

#include "core/status.h"

namespace v2v::perception {

// extra: more training state for the same archive (so it is never out of step with the rest).
using ArchiveWriter = std::function<void(torch::serialize::OutputArchive&)>;
using ArchiveReader = std::function<void(torch::serialize::InputArchive&)>;  // may throw

Status SaveCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, int step, const std::string& path,
                      const ArchiveWriter& extra = nullptr);
// Returns the step the checkpoint was written at; net and opt are restored (and extra's state:
// an error when the checkpoint was written without it).
StatusOr<int> LoadCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, const std::string& path,
                             const ArchiveReader& extra = nullptr);

}  // namespace v2v::perception
