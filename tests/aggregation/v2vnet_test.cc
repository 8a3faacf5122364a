// V2VNet's aggregation: what it must guarantee whatever its weights — cells no sender covers
// keep the own-only result, the order of senders does not matter, bad senders are counted
// and ignored, and the trained file round-trips with its config.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "aggregation/bev_warp.h"
#include "aggregation/fused_pnp.h"
#include "aggregation/v2vnet.h"

namespace v2v::aggregation {
namespace {

using perception::BevGrid;

// A V2VNet with random weights everywhere (the zero-initialised output layers too, so the
// aggregation actually changes z).
V2VNet RandomNet(const V2VNetConfig& c, uint64_t seed = 3) {
  torch::manual_seed(static_cast<int64_t>(seed));
  V2VNet net(c, BevGrid());
  torch::NoGradGuard ng;
  for (auto& p : net->parameters()) p.copy_(torch::randn_like(p) * 0.2);
  net->eval();
  return net;
}

torch::Tensor RandomZ(int64_t seed) {
  torch::manual_seed(seed);
  const BevGrid g;
  return torch::rand({1, 64, g.OutRows(), g.OutCols()});
}

double MaxDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

TEST(V2VNetTest, NoSendersAndSendersOutsideTheOverlapGiveTheOwnOnlyPath) {
  V2VNet net = RandomNet(V2VNetConfig());
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1);
  const torch::Tensor own = net->forward(z, {});
  // 500 m away: no cell of the sender's grid lies in the receiver's.
  AggregationStats st;
  const torch::Tensor far = net->forward(z, {{RandomZ(2), 0.0, Se2(500, 0, 0.3)}}, &st);
  EXPECT_EQ(MaxDiff(own, far), 0.0);
  EXPECT_EQ(st.fused, 0);
  EXPECT_EQ(st.rejected[static_cast<int>(SenderRejection::kNoOverlap)], 1);
  // And the own-only path is not the identity: the network really updates z.
  EXPECT_GT(MaxDiff(own, z), 1e-3);
}

TEST(V2VNetTest, ASenderChangesExactlyTheCellsItCovers) {
  const BevGrid g;
  V2VNet net = RandomNet(V2VNetConfig());
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1);
  const Se2 pose(60, 10, 0.5);
  const torch::Tensor own = net->forward(z, {});
  const torch::Tensor fused = net->forward(z, {{RandomZ(2), 0.05, pose}});
  const torch::Tensor mask = WarpToReceiver(RandomZ(2), pose, g).mask;  // 1 x 1 x H x W
  const torch::Tensor changed = ((fused - own).abs().amax(1, true) > 1e-6).to(torch::kFloat32);
  // Outside the overlap: bit-identical to the own-only result; inside: changed.
  EXPECT_EQ((changed * (1 - mask)).sum().item<double>(), 0.0);
  EXPECT_GT((changed * mask).sum().item<double>(), 0.95 * mask.sum().item<double>());
  EXPECT_GT(mask.sum().item<double>(), 100);
}

// The four architectures the guarantees must hold for: star / full graph, each without and
// with the sender geometry.
std::vector<V2VNetConfig> EveryTopologyAndGeometry() {
  std::vector<V2VNetConfig> out;
  for (bool geometry : {false, true})
    for (bool full : {false, true}) {
      V2VNetConfig c;
      c.full_graph = full;
      c.sender_geometry = geometry;
      out.push_back(c);
    }
  return out;
}

TEST(V2VNetTest, SenderOrderDoesNotMatter) {
  for (const V2VNetConfig& c : EveryTopologyAndGeometry()) {
    const bool full = c.full_graph;
    V2VNet net = RandomNet(c);
    torch::NoGradGuard ng;
    const torch::Tensor z = RandomZ(1);
    const std::vector<SenderInput> s{{RandomZ(2), 0.02, Se2(30, 5, 0.2)},
                                     {RandomZ(3), 0.07, Se2(-40, -8, 2.5)},
                                     {RandomZ(4), 0.0, Se2(10, 20, -1.2)}};
    const torch::Tensor a = net->forward(z, s);
    const torch::Tensor b = net->forward(z, {s[2], s[0], s[1]});
    EXPECT_LT(MaxDiff(a, b), 1e-5) << (full ? "full graph" : "star");
    EXPECT_GT(MaxDiff(a, net->forward(z, {s[0]})), 1e-3) << "senders must matter";
  }
}

// Messages computed on each overlap's bounding box only give what the whole map gives, for
// both topologies, poses that cover part of the map (rotated, off to a side, at a corner)
// and all of it; gradients flow through the cropped path.
TEST(V2VNetTest, CroppingMessagesToTheOverlapChangesNothing) {
  for (const V2VNetConfig& c : EveryTopologyAndGeometry()) {
    const bool full_graph = c.full_graph;
    V2VNet net = RandomNet(c, 5);
    const torch::Tensor z = RandomZ(1);
    const std::vector<SenderInput> senders = {{RandomZ(2), 0.02, Se2(60, 10, 0.5)},
                                              {RandomZ(3), 0.0, Se2(-30, -25, 1.57)},
                                              {RandomZ(4), 0.05, Se2(170, 60, -2.0)},
                                              {RandomZ(5), 0.0, Se2(0.5, 0.2, 0.01)}};
    torch::Tensor whole, cropped;
    {
      torch::NoGradGuard ng;
      net->crop_to_overlap = false;
      whole = net->forward(z, senders);
      net->crop_to_overlap = true;
      cropped = net->forward(z, senders);
    }
    EXPECT_LT(MaxDiff(whole, cropped), 1e-5) << (full_graph ? "full graph" : "star");
    EXPECT_GT(MaxDiff(whole, net->forward(z, {})), 1e-3);  // the senders matter at all
    // The same gradients too (training runs the cropped path), the delay compensation's
    // included (star: it runs on a crop of each sender's map).
    net->train();
    auto grads = [&](bool crop) {
      net->zero_grad();
      net->crop_to_overlap = crop;
      net->forward(z, senders).sum().backward();
      std::vector<torch::Tensor> g;
      for (const auto* p : {&net->message->from_sender->weight, &net->delay->mix_in->weight, &net->delay->depthwise->weight}) {
        EXPECT_TRUE(p->grad().defined());
        g.push_back(p->grad().defined() ? p->grad().clone() : torch::zeros_like(*p));
      }
      return g;
    };
    const auto g_whole = grads(false), g_crop = grads(true);
    for (size_t i = 0; i < g_whole.size(); ++i) {
      EXPECT_GT(g_crop[i].abs().sum().item<double>(), 0.0) << i;
      EXPECT_LT(MaxDiff(g_whole[i], g_crop[i]), 1e-3 * (1 + g_whole[i].abs().max().item<double>())) << i;
    }
  }
}

// A receiver may decode only SenderCellsRead's cells of each sender (the learned codec's
// DecodeWindow): with every other cell replaced by noise the result is the same, bit for bit,
// in the star topology; the full graph and the uncropped path read every cell (nullopt), and
// so does a pose that overlaps nothing or is not finite.
TEST(V2VNetTest, OnlyTheSenderCellsReadMatter) {
  V2VNetConfig c;
  c.sender_geometry = true;
  V2VNet net = RandomNet(c, 9);
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1);
  const std::vector<SenderInput> senders = {{RandomZ(2), 0.02, Se2(60, 10, 0.5)},
                                            {RandomZ(3), 0.0, Se2(-30, -25, 1.57)},
                                            {RandomZ(4), 0.05, Se2(170, 60, -2.0)},
                                            {RandomZ(5), 0.0, Se2(0.5, 0.2, 0.01)}};
  std::vector<SenderInput> windowed = senders;
  int64_t cells_read = 0, cells = 0;
  for (size_t i = 0; i < senders.size(); ++i) {
    std::shared_ptr<const WarpSampling> sampling;
    const std::optional<SenderCells> w = net->SenderCellsRead(senders[i].T_k_i, &sampling);
    ASSERT_TRUE(w.has_value()) << i;
    ASSERT_NE(sampling, nullptr) << i;
    windowed[i].sampling = sampling;  // the receiver hands forward the warp it computed
    ASSERT_TRUE(w->r0 >= 0 && w->rows > 0 && w->r0 + w->rows <= z.size(2) && w->c0 >= 0 && w->cols > 0 && w->c0 + w->cols <= z.size(3));
    torch::Tensor noisy = RandomZ(20 + static_cast<int64_t>(i)) * 5;
    noisy.narrow(2, w->r0, w->rows).narrow(3, w->c0, w->cols).copy_(senders[i].z.narrow(2, w->r0, w->rows).narrow(3, w->c0, w->cols));
    windowed[i].z = noisy;
    cells_read += w->rows * w->cols;
    cells += z.size(2) * z.size(3);
  }
  EXPECT_LT(cells_read, cells) << "the windows must leave some cells out for this test to mean anything";
  const torch::Tensor whole = net->forward(z, senders);
  EXPECT_TRUE(torch::equal(whole, net->forward(z, windowed)));  // windows and handed-over warps change nothing
  EXPECT_GT(MaxDiff(whole, net->forward(z, {})), 1e-3);  // the senders matter at all
  EXPECT_FALSE(net->SenderCellsRead(Se2(500, 0, 0.3)).has_value()) << "no overlap";
  EXPECT_FALSE(net->SenderCellsRead(Se2(std::nan(""), 0, 0)).has_value());
  net->crop_to_overlap = false;
  EXPECT_FALSE(net->SenderCellsRead(senders[0].T_k_i).has_value());
  net->crop_to_overlap = true;
  c.full_graph = true;
  EXPECT_FALSE(RandomNet(c, 9)->SenderCellsRead(senders[0].T_k_i).has_value());
}

// The sender geometry starts at zero: a model trained without it, copied into one with it,
// gives the same output (the warm start of `v2v train --stage v2vnet --init`). Once trained
// (non-zero), the heading steers the message and the sub-cell offset enters it.
TEST(V2VNetTest, SenderGeometryStartsAsTheModelWithoutIt) {
  for (bool full_graph : {false, true}) {
    V2VNetConfig plain_config;
    plain_config.full_graph = full_graph;
    V2VNet plain = RandomNet(plain_config, 7);
    V2VNetConfig c = plain_config;
    c.sender_geometry = true;
    V2VNet geo(c, BevGrid());
    geo->eval();
    torch::NoGradGuard ng;
    auto dst = geo->named_parameters(true);
    for (auto& p : plain->named_parameters(true)) dst[p.key()].copy_(p.value());
    const torch::Tensor z = RandomZ(1);
    const std::vector<SenderInput> s{{RandomZ(2), 0.02, Se2(30.3, 5.7, 0.4)}, {RandomZ(3), 0.0, Se2(-20.9, -8.2, 2.5)}};
    EXPECT_LT(MaxDiff(plain->forward(z, s), geo->forward(z, s)), 1e-5) << (full_graph ? "full graph" : "star");
    const torch::Tensor before = geo->forward(z, s);
    geo->message->steer_sin.copy_(torch::randn_like(geo->message->steer_sin) * 0.2);
    const torch::Tensor steered = geo->forward(z, s);
    EXPECT_GT(MaxDiff(before, steered), 1e-3);
    geo->message->from_offset->weight.copy_(torch::randn_like(geo->message->from_offset->weight));
    EXPECT_GT(MaxDiff(steered, geo->forward(z, s)), 1e-3);
    // A sender whose heading is 0 is not steered by the sine part.
    const std::vector<SenderInput> aligned{{RandomZ(2), 0.0, Se2(20.0 + 0.5 * BevGrid().OutCell(), 0, 0)}};
    geo->message->from_offset->weight.zero_();
    const torch::Tensor a = geo->forward(z, aligned);
    geo->message->steer_sin.zero_();
    EXPECT_LT(MaxDiff(a, geo->forward(z, aligned)), 1e-6);
  }
}

TEST(V2VNetTest, BadSendersAreCountedAndIgnored) {
  V2VNet net = RandomNet(V2VNetConfig());
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const SenderInput good{RandomZ(2), 0.03, Se2(20, 0, 0.1)};
  std::vector<SenderInput> s{good,
                             {torch::rand({1, 32, 10, 10}), 0.0, Se2()},   // wrong shape
                             {torch::Tensor(), 0.0, Se2()},                // no tensor
                             {RandomZ(3), 0.0, Se2(nan, 0, 0)},             // NaN pose
                             {RandomZ(3), nan, Se2(5, 0, 0)},               // NaN delay
                             {RandomZ(3), 5.0, Se2(5, 0, 0)},               // stale
                             {RandomZ(3), 0.0, Se2(0, 900, 0)}};            // no overlap
  AggregationStats st;
  const torch::Tensor out = net->forward(z, s, &st);
  EXPECT_EQ(st.fused, 1);
  EXPECT_EQ(st.rejected[static_cast<int>(SenderRejection::kBadShape)], 2);
  EXPECT_EQ(st.rejected[static_cast<int>(SenderRejection::kNonFinitePose)], 1);
  EXPECT_EQ(st.rejected[static_cast<int>(SenderRejection::kBadDelay)], 2);
  EXPECT_EQ(st.rejected[static_cast<int>(SenderRejection::kNoOverlap)], 1);
  EXPECT_EQ(MaxDiff(out, net->forward(z, {good})), 0.0);
  EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
}

TEST(V2VNetTest, DelayEntersTheCompensation) {
  V2VNet net = RandomNet(V2VNetConfig());
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1), zs = RandomZ(2);
  EXPECT_GT(MaxDiff(net->forward(z, {{zs, 0.0, Se2(10, 0, 0)}}), net->forward(z, {{zs, 0.1, Se2(10, 0, 0)}})), 1e-4);
  // Untrained, the compensation is the identity (its last layer starts at zero).
  DelayCompensation fresh(64);
  EXPECT_EQ(MaxDiff(fresh->forward(zs, 0.08), zs), 0.0);
}

// In inference the Δt plane is folded into mix_in's bias: the same function as the
// concatenated plane that training differentiates through, up to float rounding.
TEST(V2VNetTest, DelayCompensationFoldsItsDtPlaneInInference) {
  DelayCompensation d(64);
  {
    torch::NoGradGuard ng;
    for (auto& p : d->parameters()) p.copy_(torch::randn_like(p) * 0.2);
  }
  d->eval();
  const torch::Tensor zs = RandomZ(2);
  for (double dt : {0.0, 0.04, 0.1}) {
    const torch::Tensor with_grad = d->forward(zs, dt).detach();  // autograd on: the plane path
    torch::NoGradGuard ng;
    const torch::Tensor folded = d->forward(zs, dt);
    EXPECT_LT(MaxDiff(folded, with_grad), 1e-4) << dt;
    EXPECT_GT(MaxDiff(folded, zs), 1e-3) << dt;  // it did compensate
  }
}

// Inference takes its own paths (the hand sampler, the folded Δt plane, the GRU in place);
// they must compute what the autograd path computes, for both topologies.
TEST(V2VNetTest, InferenceComputesWhatTheAutogradPathComputes) {
  for (const V2VNetConfig& c : EveryTopologyAndGeometry()) {
    V2VNet net = RandomNet(c);
    const torch::Tensor z = RandomZ(1);
    const std::vector<SenderInput> s{{RandomZ(2), 0.02, Se2(30, 5, 0.2)}, {RandomZ(3), 0.07, Se2(-40, -8, 2.5)}};
    const torch::Tensor with_grad = net->forward(z, s);
    ASSERT_TRUE(with_grad.requires_grad());
    torch::NoGradGuard ng;
    const torch::Tensor fast = net->forward(z, s);
    EXPECT_LT(MaxDiff(fast, with_grad.detach()), 1e-4) << (c.full_graph ? "full graph" : "star");
    EXPECT_GT(MaxDiff(fast, z), 1e-3) << "it aggregated";
  }
}

TEST(V2VNetTest, FusedModelRoundTripsWithItsConfig) {
  V2VNetConfig c;
  c.rounds = 3;
  c.state_extra = 8;
  c.message_channels = 32;
  FusedPnp m(c, BevGrid());
  {
    torch::NoGradGuard ng;
    for (auto& p : m->parameters()) p.copy_(torch::randn_like(p));
  }
  const std::string path = (std::filesystem::path(testing::TempDir()) / ("fused_" + std::to_string(::getpid()) + ".pt")).string();
  ASSERT_TRUE(SaveFusedPnp(m, path).ok());
  auto back = LoadFusedPnp(path, BevGrid());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ((*back)->v2vnet->config.rounds, 3);
  EXPECT_EQ((*back)->v2vnet->config.message_channels, 32);
  m->eval();
  torch::NoGradGuard ng;
  const torch::Tensor z = RandomZ(1);
  EXPECT_EQ(MaxDiff(m->v2vnet->forward(z, {{RandomZ(2), 0.0, Se2(5, 5, 1)}}), (*back)->v2vnet->forward(z, {{RandomZ(2), 0.0, Se2(5, 5, 1)}})), 0.0);
  // The file records its grid: the same tensors on another cell size are refused.
  BevGrid other;
  other.cell_m = 0.4;
  const auto wrong = LoadFusedPnp(path, other);
  EXPECT_EQ(wrong.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(wrong.status().message().find("another BEV grid"), std::string::npos) << wrong.status().message();
  // A truncated file is a clear error, not a crash.
  // Files from before the sender geometry (a 5-number config) load without it; one with it
  // records it.
  for (bool geometry : {false, true}) {
    V2VNetConfig gc;
    gc.sender_geometry = geometry;
    FusedPnp g(gc, BevGrid());
    if (!geometry) g->config_buffer.set_(torch::tensor({64, 16, 64, 2, 0}, torch::kInt64));
    const std::string p2 = path + (geometry ? ".geo" : ".old");
    ASSERT_TRUE(SaveFusedPnp(g, p2).ok());
    auto loaded = LoadFusedPnp(p2, BevGrid());
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    EXPECT_EQ((*loaded)->v2vnet->config.sender_geometry, geometry);
    EXPECT_EQ(static_cast<bool>((*loaded)->v2vnet->message->from_offset), geometry);
    std::filesystem::remove(p2);
  }
  std::filesystem::resize_file(path, 1000);
  EXPECT_FALSE(LoadFusedPnp(path, BevGrid()).ok());
  EXPECT_FALSE(LoadFusedPnp(path + ".missing", BevGrid()).ok());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace v2v::aggregation
