#include "cli/fleet_run.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace v2v::cli {

void AddMethodOptions(CLI::App* cmd, aggregation::MethodOptions& o, bool codec) {
  cmd->add_option("--backbone", o.backbone_weights, "the single-vehicle network (model.pt) of No Fusion, Output Fusion and the "
                                                    "senders' z")->capture_default_str();
  cmd->add_option("--v2vnet-backbone", o.v2vnet_backbone_weights,
                  "the frozen backbone of a V2VNet model without its own (the v2vnet stage's --backbone)")->capture_default_str();
  cmd->add_option("--fusion-weights", o.fusion_weights, "V2VNet model.pt (aggregation + output network)")->capture_default_str();
  if (codec) cmd->add_option("--codec-weights", o.codec_weights, "the learned feature codec (model.pt)")->capture_default_str();
  cmd->add_option("--lidar-weights", o.lidar_weights, "LiDAR Fusion's detector (`v2v train --stage lidar`; empty: the single-vehicle network)")
      ->capture_default_str();
  cmd->add_option("--draco-bits", o.draco_bits, "LiDAR Fusion: Draco position bits")->capture_default_str()->check(CLI::Range(1, 30));
  cmd->add_option("--output-min-score", o.output_min_score, "Output Fusion: the lowest score a vehicle sends")
      ->capture_default_str()->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--output-nms-iou", o.output_nms_iou, "Output Fusion: the receiver's NMS IoU over its own and the received boxes")
      ->capture_default_str()->check(CLI::Range(0.01, 0.99));
}

void AddPipelineOptions(CLI::App* cmd, vehicle::PipelineSpec& p) {
  cmd->add_option("--method", p.method, "what the vehicles send and fuse: nofusion, output, lidar, v2vnet (raw z), v2vnet+codec (learned codec), "
                                        "v2vnet+quant8 (8-bit + zstd), mixed, "
                                        "or synthetic (fixed-size random frames, no perception; transport tests)")
      ->capture_default_str()
      ->check(CLI::IsMember({"synthetic", "nofusion", "output", "lidar", "v2vnet", "v2vnet+codec", "v2vnet+quant8", "mixed"}));
  AddMethodOptions(cmd, p.options, /*codec=*/true);
  cmd->add_flag("--sync-triggers", p.sync_triggers, "every SDV sweeps at the frame time (sim.sdv.max_trigger_offset_s = 0), as `v2v eval` assumes");
}

void AddFleetShapeOptions(CLI::App* cmd, vehicle::FleetSpec& f) {
  cmd->add_option("--seed", f.seed, "scenario (V2V-Sim snippet seed)")->capture_default_str();
  cmd->add_option("--sdvs", f.sdvs, "SDVs per fleet (the recording vehicle + its nearest candidates)")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--first-frame", f.first_frame, "first frame")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames", f.frames, "sweeps per vehicle")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--time-scale", f.time_scale, "sim seconds per wall second")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--dds", f.dds, "cyclone, fastdds or mixed")->capture_default_str()->check(CLI::IsMember({"cyclone", "fastdds", "mixed"}));
  cmd->add_option("--out", f.out, "output directory (metrics, logs, report.json)")->capture_default_str();
  cmd->add_option("--topic-suffix", f.topic_suffix, "appended to topic names (isolates concurrent fleets)");
}

void AddLinkOptions(CLI::App* cmd, vehicle::LinkSpec& l) {
  cmd->add_option("--link", l.link, "ideal, radio or trace")->capture_default_str()->check(CLI::IsMember({"ideal", "radio", "trace"}));
  cmd->add_option("--rate-scale", l.rate_scale, "multiplies the radio rate table")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--rate-mbps", l.rate_mbps, "flat radio rate instead of the distance table")->check(CLI::PositiveNumber);
  cmd->add_option("--range", l.range_m, "broadcast range, m (default 70)")->check(CLI::Range(1.0, 2000.0));
  cmd->add_option("--fragment-loss", l.fragment_loss, "flat loss rate per 1400-byte fragment, 0..1 (default: by distance)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--jitter-ms", l.jitter_ms, "access-latency jitter sigma, ms (default 0.5)")->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--window-ms", l.window_ms, "fusion deadline after the receiver's sweep start, ms")
      ->capture_default_str()->check(CLI::Range(100.0, 1000.0));
}

FleetOutcome RunFleetOnce(const GlobalOptions& g, vehicle::FleetSpec f, const std::atomic<bool>* interrupt) {
  f.node_binary = SelfBinary();
  f.config = g.config_path;
  f.pki_script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
  // A live line while the nodes run: redrawn in place on a terminal, every 10 s otherwise.
  const bool tty = isatty(fileno(stderr));
  double next_log_s = 10;
  vehicle::FleetRunCallbacks cb;
  cb.log = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  cb.progress = [&](const runtime::FleetProgress& p) {
    if (tty) {
      std::fprintf(stderr, "\r\033[Kfleet: %s", runtime::ToString(p).c_str());
    } else if (p.elapsed_s >= next_log_s) {
      std::fprintf(stderr, "fleet: %s\n", runtime::ToString(p).c_str());
      next_log_s = p.elapsed_s + 10;
    }
    std::fflush(stderr);
  };
  auto r = vehicle::RunFleetSpec(f, interrupt, cb);
  if (tty) std::fprintf(stderr, "\n");
  Check(r.status());
  std::cout << r->table << "report: " << f.out << "/report.json\n";
  std::cout.flush();
  return {nlohmann::json::parse(r->report_json, nullptr, false), r->all_ok, r->verified};
}

}  // namespace v2v::cli
