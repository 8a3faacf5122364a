// FusedPnp: the trained parts of V2VNet — the aggregation (v2vnet.h) and its output network
// (fine-tuned from the single-vehicle one) — in one module and one weights file. The LiDAR
// backbone is the single-vehicle one (deploy/models/pretrain), frozen. The file stores the
// V2VNetConfig it was trained with, so loading needs no flags. Include from .cc files only.
#pragma once

#include <torch/torch.h>

#include <string>

#include "aggregation/v2vnet.h"
#include "core/status.h"
#include "perception/pnp_net.h"

namespace v2v::aggregation {

struct FusedPnpImpl : torch::nn::Module {
  FusedPnpImpl(const V2VNetConfig& c, const perception::BevGrid& grid);
  V2VNet v2vnet{nullptr};
  perception::OutputNetwork head{nullptr};
  torch::Tensor config_buffer;  // {z_channels, state_extra, message_channels, rounds, full_graph, sender_geometry}
  perception::BevGrid grid;     // recorded in the file (perception::WriteGridRecord)
};
TORCH_MODULE(FusedPnp);

Status SaveFusedPnp(FusedPnp& model, const std::string& path);
StatusOr<FusedPnp> LoadFusedPnp(const std::string& path, const perception::BevGrid& grid);

}  // namespace v2v::aggregation
