#include "aggregation/fused_pnp.h"
#include "core/model_paths.h"

namespace v2v::aggregation {

FusedPnpImpl::FusedPnpImpl(const V2VNetConfig& c, const perception::BevGrid& g, bool own_backbone) : grid(g) {
  const perception::NetConfig net{grid.Channels(), c.z_channels};
  v2vnet = register_module("v2vnet", V2VNet(c, grid));
  head = register_module("head", perception::OutputNetwork(net));
  if (own_backbone) backbone = register_module("backbone", perception::LidarBackbone(net));
  config_buffer = register_buffer("config", torch::tensor({c.z_channels, c.state_extra, c.message_channels, c.rounds, c.full_graph ? 1 : 0,
                                                           c.sender_geometry ? 1 : 0, own_backbone ? 1 : 0},
                                                          torch::kInt64));
}

Status SaveFusedPnp(FusedPnp& model, const std::string& path) { return perception::SaveWeights(*model, model->grid, path); }

StatusOr<FusedPnp> LoadFusedPnp(const std::string& given, const perception::BevGrid& grid) {
  const std::string path = ResolveModelPath(given);
  try {
    torch::serialize::InputArchive in;
    in.load_from(path);
    V2V_RETURN_IF_ERROR(perception::CheckGridRecord(in, grid, path));
    torch::Tensor cfg;
    in.read("config", cfg, /*is_buffer=*/true);
    // 5 numbers: files written before sender_geometry existed (trained without it); 6:
    // before the joint stage (no own backbone).
    if (cfg.numel() < 5 || cfg.numel() > 7) return DataLossError(path + ": bad V2VNet config record");
    V2VNetConfig c;
    c.z_channels = static_cast<int>(cfg[0].item<int64_t>());
    c.state_extra = static_cast<int>(cfg[1].item<int64_t>());
    c.message_channels = static_cast<int>(cfg[2].item<int64_t>());
    c.rounds = static_cast<int>(cfg[3].item<int64_t>());
    c.full_graph = cfg[4].item<int64_t>() != 0;
    c.sender_geometry = cfg.numel() >= 6 && cfg[5].item<int64_t>() != 0;
    const bool own_backbone = cfg.numel() == 7 && cfg[6].item<int64_t>() != 0;
    if (c.z_channels <= 0 || c.z_channels > 1024 || c.state_extra < 0 || c.state_extra > 1024 || c.message_channels <= 0 ||
        c.message_channels > 1024 || c.rounds < 0 || c.rounds > 16)
      return DataLossError(path + ": implausible V2VNet config");
    FusedPnp m(c, grid, own_backbone);
    m->load(in);
    m->eval();
    return m;
  } catch (const std::exception& e) {
    return DataLossError("cannot load V2VNet weights " + path + " (missing, corrupt, or another grid): " +
                         std::string(e.what()).substr(0, 300));
  }
}

}  // namespace v2v::aggregation
