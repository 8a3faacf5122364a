// FusedPnp: the trained parts of V2VNet — the aggregation (v2vnet.h) and its output network
// (fine-tuned from the single-vehicle one) — in one module and one weights file, and, after
// the joint stage (the paper's joint fine-tune), its own LiDAR backbone. Without one, V2VNet's
// z comes from the single-vehicle backbone (deploy/models/pretrain), frozen. The file stores
// the V2VNetConfig it was trained with, so loading needs no flags. Include from .cc files only.
#pragma once

#include <torch/torch.h>

#include <string>

#include "aggregation/v2vnet.h"
#include "core/status.h"
#include "perception/pnp_net.h"

namespace v2v::aggregation {

struct FusedPnpImpl : torch::nn::Module {
  FusedPnpImpl(const V2VNetConfig& c, const perception::BevGrid& grid, bool own_backbone = false);
  V2VNet v2vnet{nullptr};
  perception::OutputNetwork head{nullptr};
  perception::LidarBackbone backbone{nullptr};  // null unless trained jointly
  // {z_channels, state_extra, message_channels, rounds, full_graph, sender_geometry, own_backbone}
  torch::Tensor config_buffer;
  perception::BevGrid grid;     // recorded in the file (perception::WriteGridRecord)
};
TORCH_MODULE(FusedPnp);

// The backbone whose z V2VNet was trained on: the model's own, else the single-vehicle one.
inline perception::LidarBackbone& V2VNetBackbone(FusedPnp& fused, perception::PnpNet& single) {
  return fused && fused->backbone ? fused->backbone : single->backbone;
}

Status SaveFusedPnp(FusedPnp& model, const std::string& path);
StatusOr<FusedPnp> LoadFusedPnp(const std::string& path, const perception::BevGrid& grid);

}  // namespace v2v::aggregation
