// Offline evaluation of the V2V methods on V2V-Sim (torch-free interface): No Fusion,
// Output Fusion, LiDAR Fusion (Draco-coded sweeps), V2VNet (raw float32 features) and
// V2VNet with the learned codec, all fed from the same examples (fusion_example.h), so the
// methods differ only in what they send and how they fuse. Also the mixed fleet.
//
// Per frame: the snippet's recording vehicle receives; the SDVs are a share of the
// candidates within 70 m (at most max_senders of them, the paper's up-to-7 SDVs); each
// sender's sweep starts U(0, delay_max_s) before the receiver's; the receiver is told each
// sender's pose with Gaussian position / von Mises heading noise. Every vehicle drops
// detections on its own footprint before NMS and publishing (perception/own_footprint.h).
// Scoring as `v2v eval --method nofusion`: every object in the receiver's region, the
// receiver and the other SDVs ignored; AP also by LiDAR points on the object from the
// receiver's own sweep (0, 1-6, 7-20, > 20) and by speed.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "aggregation/method.h"
#include "core/status.h"
#include "perception/bev_grid.h"
#include "perception/metrics.h"
#include "perception/paired_bootstrap.h"
#include "sim/dataset.h"
#include "sim/sim_config.h"

namespace v2v::aggregation {

// The models and settings (weights, Draco bits, Output Fusion's send threshold) are
// MethodOptions' (aggregation/method.h): the fleet's vehicles run with the same defaults.
struct FusionEvalOptions : MethodOptions {
  // The documented accuracy is the float32 network's; --precision bf16 measures the vehicles'.
  FusionEvalOptions() { precision = "fp32"; }
  // Any of aggregation/method.h's kMethods.
  std::vector<std::string> methods{"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
  sim::Split split = sim::Split::kTest;
  int snippets = 50;
  int frame_stride = 25;
  int threads = 2;
  double sdv_share = 1.0;
  int max_senders = 6;
  double delay_max_s = 0;
  double pose_sigma_m = 0;
  double heading_sigma_deg = 0;
  uint64_t seed = 7;
  // Paired bootstrap over frames of each fusion method against each baseline (0: none).
  int bootstrap_resamples = 1000;
  // Non-empty: the one method's output network records its activation ranges (float32) and
  // they are written here as an int8 calibration (perception/int8_head.h).
  std::string calibrate_int8;
};

inline constexpr std::array<const char*, 4> kPointBuckets{"0", "1-6", "7-20", ">20"};
inline constexpr std::array<const char*, 3> kSpeedBuckets{"0-1 m/s", "1-10 m/s", ">10 m/s"};
// An object is moving from this speed on (the second speed bucket's lower edge): what delay
// compensation is for, so the delay study reports it apart.
inline constexpr double kMovingMps = 1.0;

struct MethodEval {
  std::string method;
  perception::Metrics all;
  std::array<perception::Metrics, 4> by_points;  // kPointBuckets
  std::array<perception::Metrics, 3> by_speed;   // kSpeedBuckets
  perception::Metrics moving;                    // objects at >= kMovingMps only (the rest ignored)
  double bytes_per_message = 0;  // mean over messages sent
  double bytes_p99 = 0;          // over messages sent (core/stats.h Quantile)
  double one_packet_share = 0;   // messages sent of at most one ITS-G5 packet (kOnePacketBytes)
  std::vector<double> message_bytes;  // each message sent
  int64_t messages = 0;          // of those, messages the receiver fused (AsReceived)
  double ms_receiver = 0;        // per frame: the receiver's fusion + output network + decoding
  std::vector<perception::EvalFrame> frames;
  std::vector<perception::EvalFrame> moving_frames;  // the same frames scored on moving objects only
};

struct FusionEvalResult {
  int frames = 0;
  double mean_senders = 0;
  std::array<int, 8> senders_histogram{};  // frames with 0..7 senders
  int rejected_senders = 0;                // by V2VNet's input checks (all reasons)
  std::vector<MethodEval> methods;
  std::string v2vnet_graph;  // MethodModels::V2VNetGraph() of the V2VNet evaluated (empty: none)
  // Every evaluated method that is not a baseline (MethodInfo::baseline) against every evaluated baseline, on
  // AP@0.5, AP@0.7 (points) and l2 at 3 s (m), with 95 % intervals over frames.
  std::vector<perception::PairedDifference> paired_differences;
  std::vector<perception::PairedDifference> paired_differences_moving;  // the same on moving objects only
};

StatusOr<FusionEvalResult> EvaluateFusion(const sim::SimConfig& c, const perception::BevGrid& g, const FusionEvalOptions& o,
                                          const std::function<void(int, int)>& progress = nullptr);

// {"frames", "options", "methods": [{"method", "ap50", "ap70", "l2", "tcr", "by_points", ...}],
//  "paired_differences": [{"method", "baseline", "metric", "observed", "mean", "ci95": [lo, hi]}],
//  "paired_differences_moving": the same on moving objects only}.
std::string FusionEvalToJson(const FusionEvalResult& r, const FusionEvalOptions& o);
// Markdown table: method | AP@0.5 | AP@0.7 | l2 1/2/3 s | TCR | bytes/message.
std::string FusionEvalTable(const FusionEvalResult& r);
// Markdown table: method - baseline | AP@0.5 | AP@0.7 | l2 3 s, each "observed [lo, hi]"
// (r.paired_differences, or with `moving` r.paired_differences_moving).
std::string PairedDifferencesTable(const FusionEvalResult& r, bool moving = false);

}  // namespace v2v::aggregation
