#include "aggregation/method_settings.h"

namespace v2v::aggregation {

std::vector<Setting> MethodSettings(MethodOptions& o) {
  return {
      Setting("backbone_weights", "--backbone", "the single-vehicle network (model.pt) of No Fusion, Output Fusion and the senders' z",
              &o.backbone_weights),
      Setting("v2vnet_backbone_weights", "--v2vnet-backbone",
              "the frozen backbone of a V2VNet model without its own (the v2vnet stage's --backbone)", &o.v2vnet_backbone_weights),
      Setting("fusion_weights", "--fusion-weights", "V2VNet model.pt (aggregation + output network)", &o.fusion_weights),
      Setting("codec_weights", "--codec-weights", "the learned feature codec (model.pt)", &o.codec_weights),
      Setting("codec_budget_bytes", "--codec-budget",
              "the learned codec's rate target, bytes per message (1398: one ITS-G5 packet): it sends the latent cells that "
              "carry the most bits, as many as fit; 0: every cell",
              &o.codec_budget_bytes)
          .Range(0, 65535),
      Setting("codec_object_score", "--codec-object-score",
              "under --codec-budget: the latent cells where the sender's own detection score (V2VNet's output network on "
              "its own z alone) reaches this go first (Where2comm's selection), then the rest, each by bits; 0: by bits only",
              &o.codec_object_score)
          .Range(0, 1),
      Setting("lidar_weights", "--lidar-weights",
              "LiDAR Fusion's detector (`v2v train --stage lidar`; empty: the single-vehicle network)", &o.lidar_weights),
      Setting("draco_bits", "--draco-bits", "LiDAR Fusion: Draco position bits", &o.draco_bits).Range(1, 30),
      Setting("output_min_score", "--output-min-score", "Output Fusion: the lowest score a vehicle sends", &o.output_min_score)
          .Range(0, 0.99),
      Setting("output_nms_iou", "--output-nms-iou", "Output Fusion: the receiver's NMS IoU over its own and the received boxes",
              &o.output_nms_iou)
          .Range(0.01, 0.99),
      Setting("precision", "--precision",
              "the dense convs in inference (backbone, output networks, the codec's synthesis transform): fp32, bf16 "
              "(needs AVX512_BF16), int8 (the output networks' blocks at int8 from the calibration beside their weights, "
              "model.int8.json; the rest as auto) or auto (bf16 where the CPU has it)",
              &o.precision)
          .OneOf({"auto", "fp32", "bf16", "int8"}),
      Setting("z_channels", nullptr, "channels of z (the shipped networks': 64)", &o.z_channels).Range(1, 1024),
  };
}

}  // namespace v2v::aggregation
