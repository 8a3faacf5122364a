// The fusion methods, one registry: what each is called on the command line, in reports
// and on the wire-facing side, and the models and settings they share. Every consumer —
// the offline evaluation (`v2v eval`, the studies), the vehicle node (`v2v fleet` / `node`)
// and the offline reference of `--verify` — names methods through here and runs them
// through the one implementation in fusion_method.h. Torch-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "aggregation/output_fusion.h"
#include "core/status.h"
#include "perception/metrics.h"
#include "runtime/messages.h"

namespace v2v::aggregation {

// Values are the order of kMethods (report ids; do not renumber).
enum class Method : uint8_t { kNoFusion = 0, kOutput, kLidar, kV2VNet, kV2VNetCodec, kMixed, kV2VNetQuant8 };

struct MethodInfo {
  Method method;
  const char* name;
  const char* sends;  // what a sender of this method publishes
  bool baseline;      // compared against (paired differences), not a V2VNet variant
};

inline constexpr MethodInfo kMethods[] = {
    {Method::kNoFusion, "nofusion", "nothing", true},
    {Method::kOutput, "output", "its own detections scoring >= the send threshold (DetectionFrame)", true},
    {Method::kLidar, "lidar", "its current sweep, Draco-coded (LidarFrame)", true},
    {Method::kV2VNet, "v2vnet", "z as raw float32 (FeatureFrame)", false},
    {Method::kV2VNetCodec, "v2vnet+codec", "z through the learned hyperprior codec, rANS-coded (FeatureFrame)", false},
    {Method::kMixed, "mixed", "one of lidar / v2vnet+codec / output, fixed per vehicle and frame (MixedChoice)", false},
    {Method::kV2VNetQuant8, "v2vnet+quant8", "z quantised to 8 bits + zstd (FeatureFrame)", false},
};

const MethodInfo& Info(Method m);
inline const char* MethodName(Method m) { return Info(m).name; }
StatusOr<Method> ParseMethod(const std::string& name);
// "nofusion, output, ..." for help texts and errors.
std::string MethodNameList();
// {"nofusion", "output", ...}, in kMethods' order (valid values of a method option).
std::vector<std::string> MethodNames();
// "output,v2vnet" -> {"output", "v2vnet"}, each a method name; "all" -> the Table 1 methods
// (nofusion, output, lidar, v2vnet, v2vnet+codec). InvalidArgument names an unknown one.
StatusOr<std::vector<std::string>> ParseMethodList(const std::string& text);
// Whether the method fuses (or, for mixed, a vehicle of it sends or decodes) `part`.
bool Uses(Method m, Method part);

// What a mixed-fleet vehicle sends at `frame`: kLidar, kV2VNetCodec or kOutput, 1/3 each.
Method MixedChoice(uint64_t scene_seed, int actor, int frame);
// What a vehicle of method m sends at `frame` (m itself unless mixed).
inline Method SendKind(Method m, uint64_t scene_seed, int actor, int frame) {
  return m == Method::kMixed ? MixedChoice(scene_seed, actor, frame) : m;
}

// The models and settings every method's sender and receiver run with. Defaults are the
// shipped models (deploy/models/*/manifest.json).
struct MethodOptions {
  // The single-vehicle network: No Fusion, Output Fusion's senders and receiver — the
  // pretrained network continued with the care V2VNet's chain got (its manifest).
  std::string backbone_weights = "deploy/models/pretrain_box/model.pt";
  // V2VNet (aggregation + output network, and after the joint stage its own backbone).
  std::string fusion_weights = "deploy/models/delay/model.pt";
  // The frozen backbone a V2VNet model without its own was trained on (the v2vnet stage's
  // --backbone); unused for the shipped model, which carries its own.
  std::string v2vnet_backbone_weights = "deploy/models/pretrain/model.pt";
  // Trained on the z of the shipped V2VNet's own backbone: a codec must match the backbone
  // whose z it codes (deploy/models/codec is the pretrained one's).
  std::string codec_weights = "deploy/models/codec_joint/model.pt";
  // The learned codec's rate target in bytes per message (compression/learned/learned_codec.h:
  // the sparse form, issue 28); 0: the dense form, no target.
  int codec_budget_bytes = 0;
  // Under a budget: the latent cells where the sender's own detection score (V2VNet's output
  // network on its own z alone) reaches this go first, then the rest, each by bits
  // (Where2comm's selection, issue 28); 0: by bits only. Costs the sender that head.
  double codec_object_score = 0;
  // LiDAR Fusion's detector, trained on merged sweeps (`v2v train --stage lidar`); empty:
  // the single-vehicle network, which never saw a merged cloud.
  std::string lidar_weights = "deploy/models/lidar/model.pt";
  int draco_bits = 11;                           // LiDAR Fusion's Draco position bits
  double output_min_score = kOutputSendMinScore;  // Output Fusion: boxes sent score at least this
  double output_nms_iou = 0.1;  // Output Fusion's receiver: NMS IoU over own and received boxes
  int z_channels = 64;
  // The dense convs' inference arithmetic (core/inference_precision.h): auto is bf16
  // where the CPU multiplies bfloat16 natively, else fp32. Offline evaluation defaults to
  // fp32 (FusionEvalOptions); docs/bench/vehicle.md measures what bf16 costs.
  std::string precision = "auto";
};

// ScoredDetection <-> the wire's Detection (float32; waypoints as core/trajectory.h:
// positions in the detection's frame every 0.5 s).
runtime::Detection ToWire(const perception::ScoredDetection& d);
perception::ScoredDetection FromWire(const runtime::Detection& d);

// What an Output Fusion message carries per detection (box, score, 6 waypoints as float32)
// and around them (the frame header), in bytes: the size `v2v eval` reports for it.
inline constexpr double kDetectionBytes = 72, kDetectionHeaderBytes = 32;

}  // namespace v2v::aggregation
