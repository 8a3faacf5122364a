#include "cli/fusion_commands.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aggregation/train/fusion_bench.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "perception/line_plot.h"
#include "perception/pr_plot.h"
#include "perception/rate_plot.h"
#include "core/model_paths.h"

namespace v2v::cli {
namespace {

namespace fs = std::filesystem;
using aggregation::FusionEvalOptions;
using aggregation::FusionEvalResult;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

int FramesPerSnippet(const sim::SimConfig& c, int stride) { return (c.NumFrames() - c.dataset.first_frame + stride - 1) / stride; }

FusionEvalResult RunOne(const sim::SimConfig& c, const perception::BevGrid& grid, const FusionEvalOptions& o, const std::string& label) {
  for (const std::string& w : {o.backbone_weights})
    if (!fs::exists(ResolveModelPath(w))) throw CommandError("weights not found: " + w);
  ProgressBar bar(label, std::min(o.snippets, sim::SplitSeeds(c.dataset, o.split).count) * FramesPerSnippet(c, o.frame_stride));
  auto r = aggregation::EvaluateFusion(c, grid, o, [&](int d, int) { bar.Update(d); });
  bar.Finish();
  Check(r.status());
  return *std::move(r);
}

const aggregation::MethodEval* Find(const FusionEvalResult& r, const std::string& m) {
  for (const auto& me : r.methods)
    if (me.method == m) return &me;
  return nullptr;
}

std::string VisibilityTable(const FusionEvalResult& r) {
  std::ostringstream s;
  s << "| method |";
  for (const char* b : aggregation::kPointBuckets) s << " AP@0.5 " << b << " pts |";
  for (const char* b : aggregation::kSpeedBuckets) s << " AP@0.5 " << b << " |";
  s << "\n|---|";
  for (size_t i = 0; i < aggregation::kPointBuckets.size() + aggregation::kSpeedBuckets.size(); ++i) s << "---|";
  s << "\n";
  auto cell = [&](const perception::Metrics& m) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.1f (%d) |", 100 * m.ap50.ap, m.ap50.num_ground_truth);
    s << buf;
  };
  for (const auto& me : r.methods) {
    s << "| " << me.method << " |";
    for (const auto& m : me.by_points) cell(m);
    for (const auto& m : me.by_speed) cell(m);
    s << "\n";
  }
  return s.str();
}

// A sweep of one study parameter: one evaluation per level, AP@0.7 per method against it.
struct Level {
  double x;
  std::function<void(FusionEvalOptions&)> apply;
};

void RunSweep(const sim::SimConfig& c, const FusionEvalCli& f, const std::string& study, const std::string& x_label,
              const std::vector<Level>& levels, const std::vector<std::string>& methods) {
  nlohmann::json j;
  j["study"] = study;
  std::vector<perception::LineSeries> series;
  for (const std::string& m : methods) series.push_back({m, {}, {}});
  std::ostringstream md;
  md << "| " << x_label << " |";
  for (const auto& m : methods) md << " " << m << " AP@0.5 / 0.7 |";
  md << "\n|---|";
  for (size_t i = 0; i < methods.size(); ++i) md << "---|";
  md << "\n";
  for (const Level& lv : levels) {
    FusionEvalOptions o = f.options;
    o.methods = methods;
    lv.apply(o);
    char label[64];
    std::snprintf(label, sizeof label, "%s %g", study.c_str(), lv.x);
    const FusionEvalResult r = RunOne(c, f.grid, o, label);
    j["levels"].push_back({{"x", lv.x}, {"result", nlohmann::json::parse(aggregation::FusionEvalToJson(r, o))}});
    md << "| " << lv.x << " |";
    for (size_t k = 0; k < methods.size(); ++k) {
      const auto* me = Find(r, methods[k]);
      series[k].x.push_back(lv.x);
      series[k].y.push_back(100 * me->all.ap70.ap);
      char buf[64];
      std::snprintf(buf, sizeof buf, " %.1f / %.1f |", 100 * me->all.ap50.ap, 100 * me->all.ap70.ap);
      md << buf;
    }
    md << "\n";
    std::printf("%s = %g:\n%s", x_label.c_str(), lv.x, aggregation::FusionEvalTable(r).c_str());
  }
  const fs::path dir(f.out_dir);
  Check(WriteFileAtomically((dir / (study + ".json")).string(), j.dump(1) + "\n"));
  Check(WriteFileAtomically((dir / (study + ".md")).string(), md.str()));
  Check(perception::WriteLinePlotPng(series, "V2V-Sim " + std::string(sim::SplitName(f.options.split)) + ": " + study, x_label,
                                     "AP@0.7 (%)", (dir / (study + ".png")).string()));
  std::printf("%s\nwrote %s/%s.{json,md,png}\n", md.str().c_str(), f.out_dir.c_str(), study.c_str());
}

}  // namespace

std::shared_ptr<aggregation::FusionTrainOptions> AddFusionTrainOptions(CLI::App* cmd) {
  auto o = std::make_shared<aggregation::FusionTrainOptions>();
  cmd->add_option("--rounds", o->rounds, "v2vnet: message-passing rounds L")->capture_default_str()->check(CLI::Range(0, 8));
  cmd->add_flag("--full-graph", o->full_graph, "v2vnet: update every node each round (the paper's graph; O(N^2) messages) instead of the star around the receiver");
  cmd->add_option("--sender-geometry", o->sender_geometry,
                  "v2vnet: the message CNN's sender half is steered by the relative heading and sees each cell's sub-cell offset (aggregation/v2vnet.h)")
      ->capture_default_str();
  cmd->add_option("--cache-examples", o->cache_examples,
                  "v2vnet/joint/delay: multi-vehicle examples precomputed (z of the frozen backbone; joint: BEV occupancy, 320 KB a vehicle) and sampled by the steps")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--backbone-lr-scale", o->backbone_lr_scale, "joint: the backbone's learning rate relative to --lr")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--box-beta", o->box_beta,
                  "pretrain/v2vnet/joint/delay/lidar: smooth-l1 threshold of the box loss, in the targets' units (centre offsets in cells); below 1 it keeps pulling at sub-cell errors")
      ->capture_default_str()->check(CLI::Range(0.01, 10.0));
  cmd->add_option("--weight-ema", o->weight_ema,
                  "v2vnet/joint/delay: ship a moving average of the trained weights with this decay per step, e.g. 0.995 (0: the last weights); model_last.pt keeps the last ones, the checkpoint both")
      ->capture_default_str()->check(CLI::Range(0.0, 0.9999));
  cmd->add_option("--draco-bits", o->draco_bits, "lidar: Draco position bits of the senders' sweeps (as v2v eval)")
      ->capture_default_str()->check(CLI::Range(6, 20));
  cmd->add_option("--max-delay", o->max_delay_s, "delay: senders' sweeps start U(0, this) seconds before the receiver's")
      ->capture_default_str()->check(CLI::Range(0.0, 0.5));
  return o;
}

void RunFusionTrain(const sim::SimConfig& config, const perception::BevGrid& grid, aggregation::FusionTrainOptions o) {
  if (!fs::exists(ResolveModelPath(o.backbone_weights))) throw CommandError("backbone weights not found: " + o.backbone_weights);
  if (!o.init.empty() && !fs::exists(ResolveModelPath(o.init))) throw CommandError("--init model not found: " + o.init);
  std::unique_ptr<ProgressBar> cache_bar, train_bar;
  auto r = aggregation::TrainFusion(config, grid, o, [&](const aggregation::FusionTrainProgress& p) {
    if (p.phase == "cache") {
      if (!cache_bar) cache_bar = std::make_unique<ProgressBar>("cache examples", p.total);
      cache_bar->Update(p.done);
      if (p.done == p.total) cache_bar->Finish();
      return;
    }
    if (!train_bar) train_bar = std::make_unique<ProgressBar>("train " + o.stage, p.total);
    train_bar->Update(p.done);
    if (p.done % 100 == 0) std::fprintf(stderr, "step %d loss %.4f %.1f samples/s\n", p.done, p.loss, p.samples_per_s);
  });
  if (train_bar) train_bar->Finish();
  Check(r.status());
  std::printf("%s after %d steps (%.0f s training, %.0f s building %d examples, %.2f senders each); loss %.4f; model: %s/model.pt\n",
              r->finished ? "finished" : "stopped (budget or --stop-after-steps)", r->steps_done, r->seconds, r->cache_seconds,
              r->cache_examples, r->mean_senders, r->final_loss, o.out_dir.c_str());
}

std::shared_ptr<FusionEvalCli> AddFusionEvalOptions(CLI::App* cmd) {
  auto f = std::make_shared<FusionEvalCli>();
  auto& o = f->options;
  cmd->add_option("--study", f->study, "run a study of the paper: table1, delay, pose-noise, density, compression, visibility, mixed")
      ->check(CLI::IsMember({"table1", "delay", "pose-noise", "density", "compression", "visibility", "mixed"}));
  cmd->add_option("--study-dir", f->out_dir, "studies write STUDY.json, STUDY.md and STUDY.png here")->capture_default_str();
  cmd->add_option("--backbone", o.backbone_weights, "fusion methods: the single-vehicle network (model.pt) of No Fusion and Output Fusion")->capture_default_str();
  cmd->add_option("--v2vnet-backbone", o.v2vnet_backbone_weights,
                  "the frozen backbone of a V2VNet model without its own (the v2vnet stage's --backbone)")->capture_default_str();
  cmd->add_option("--fusion-weights", o.fusion_weights, "V2VNet model.pt")->capture_default_str();
  cmd->add_option("--lidar-weights", o.lidar_weights, "LiDAR Fusion's detector (model.pt of `v2v train --stage lidar`; empty: the single-vehicle network)")
      ->capture_default_str();
  cmd->add_option("--sdv-share", o.sdv_share, "share of the candidate vehicles that are SDVs")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--max-senders", o.max_senders, "at most this many senders per receiver")->capture_default_str()->check(CLI::Range(0, 15));
  cmd->add_option("--delay", o.delay_max_s, "senders' sweeps start U(0, this) s before the receiver's")->capture_default_str()->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--pose-noise", o.pose_sigma_m, "Gaussian sigma (m, per axis) on the senders' reported positions")->capture_default_str()->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--heading-noise", o.heading_sigma_deg, "von Mises sigma (degrees) on the senders' reported headings")->capture_default_str()->check(CLI::Range(0.0, 45.0));
  cmd->add_option("--bootstrap", o.bootstrap_resamples, "paired bootstrap resamples over frames for the 95 % intervals of each fusion method against each baseline (0: none)")
      ->capture_default_str()->check(CLI::Range(0, 100000));
  cmd->add_option("--output-min-score", o.output_min_score, "Output Fusion: the lowest score a sender sends")
      ->capture_default_str()->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--output-nms-iou", o.output_nms_iou, "Output Fusion: the receiver's NMS IoU over its own and the received boxes")
      ->capture_default_str()->check(CLI::Range(0.01, 0.99));
  cmd->add_option("--draco-bits", o.draco_bits, "LiDAR Fusion: Draco position quantisation bits")->capture_default_str()->check(CLI::Range(6, 20));
  return f;
}

// Every method's detections and the shared ground truth, for `v2v score` or outside scorers.
void DumpScoringFiles(const std::string& dir, const std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>>& methods) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw CommandError("cannot create " + dir + ": " + ec.message());
  std::string names;
  for (size_t i = 0; i < methods.size(); ++i) {
    const std::string det = methods[i].first + "_det.json";
    Check(perception::WriteScoringFiles(*methods[i].second, i == 0 ? (fs::path(dir) / "gt.json").string() : "",
                                        (fs::path(dir) / det).string()));
    names += (i ? ", " : "") + det;
  }
  std::printf("wrote %s/gt.json and %s (score with v2v score --gt --det)\n", dir.c_str(), names.c_str());
}

void RunFusionEval(const sim::SimConfig& c, FusionEvalCli& f, const std::string& method, const std::string& out_json,
                   const std::string& plot) {
  const fs::path dir(f.out_dir);
  if (!f.study.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw CommandError("cannot create " + f.out_dir + ": " + ec.message());
  }
  const std::vector<std::string> core{"output", "lidar", "v2vnet"};
  if (f.study.empty() || f.study == "table1" || f.study == "visibility" || f.study == "mixed") {
    FusionEvalOptions o = f.options;
    if (f.study == "mixed") o.methods = {"nofusion", "output", "lidar", "v2vnet+codec", "mixed"};
    else if (!f.study.empty()) o.methods = {"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
    else if (method == "all") o.methods = {"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
    else o.methods = SplitList(method);
    const FusionEvalResult r = RunOne(c, f.grid, o, f.study.empty() ? "eval" : f.study);
    std::printf("%d frames, %.2f senders per receiver on average:\n%s\nAP@0.5 by LiDAR points on the object (receiver's own sweep) and by speed (objects):\n%s",
                r.frames, r.mean_senders, aggregation::FusionEvalTable(r).c_str(), VisibilityTable(r).c_str());
    if (!r.paired_differences.empty())
      std::printf("\nPaired differences over frames, observed [95 %% bootstrap interval, %d resamples]:\n%s", o.bootstrap_resamples,
                  aggregation::PairedDifferencesTable(r).c_str());
    for (const auto& me : r.methods) std::printf("%s: %.1f ms per frame at the receiver (%d threads)\n", me.method.c_str(), me.ms_receiver, o.threads);
    const std::string json = aggregation::FusionEvalToJson(r, o) + "\n";
    if (!out_json.empty()) Check(WriteFileAtomically(out_json, json));
    std::vector<std::pair<std::string, const perception::ApResult*>> curves;
    for (const auto& me : r.methods) curves.push_back({me.method + " IoU 0.7", &me.all.ap70});
    if (!plot.empty()) Check(perception::WritePrCurvePng(curves, plot));
    if (!f.dump_dir.empty()) {
      std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>> dumped;
      for (const auto& me : r.methods) dumped.push_back({me.method, &me.frames});
      DumpScoringFiles(f.dump_dir, dumped);
    }
    if (!f.study.empty()) {
      Check(WriteFileAtomically((dir / (f.study + ".json")).string(), json));
      Check(WriteFileAtomically((dir / (f.study + ".md")).string(),
                                f.study == "visibility" ? VisibilityTable(r)
                                                        : aggregation::FusionEvalTable(r) + "\nPaired differences over frames, observed [95 % bootstrap interval]:\n\n" +
                                                              aggregation::PairedDifferencesTable(r)));
      Check(perception::WritePrCurvePng(curves, (dir / (f.study + ".png")).string()));
      std::printf("wrote %s/%s.{json,md,png}\n", f.out_dir.c_str(), f.study.c_str());
    }
    return;
  }
  if (f.study == "delay") {
    std::vector<Level> lv;
    for (double t : {0.0, 0.025, 0.05, 0.075, 0.1}) lv.push_back({t, [t](FusionEvalOptions& o) { o.delay_max_s = t; }});
    RunSweep(c, f, "delay", "max delay t (s), delays U(0, t)", lv, core);
  } else if (f.study == "pose-noise") {
    std::vector<Level> lv;
    for (int k = 0; k <= 4; ++k)
      lv.push_back({0.1 * k, [k](FusionEvalOptions& o) {
                      o.pose_sigma_m = 0.1 * k;
                      o.heading_sigma_deg = 1.0 * k;
                    }});
    RunSweep(c, f, "pose-noise", "position sigma (m); heading sigma = 10 x that in degrees", lv, core);
  } else if (f.study == "density") {
    std::vector<Level> lv;
    for (double s : {0.0, 0.25, 0.5, 0.75, 1.0}) lv.push_back({s, [s](FusionEvalOptions& o) { o.sdv_share = s; }});
    RunSweep(c, f, "density", "share of candidate vehicles that are SDVs", lv, {"nofusion", "output", "lidar", "v2vnet"});
  } else if (f.study == "compression") {
    // Accuracy against bytes per message: Draco at three quantisations for LiDAR Fusion,
    // raw float32 and learned-coded features for V2VNet, Output Fusion's detections.
    nlohmann::json j;
    j["study"] = "compression";
    perception::RateSeries lidar{"LiDAR Fusion (Draco)", {}}, v2v{"V2VNet", {}}, out{"Output Fusion", {}};
    std::vector<perception::RateReference> refs;
    std::ostringstream md;
    md << "| method | bytes/message | AP@0.5 | AP@0.7 |\n|---|---|---|---|\n";
    for (int bits : {11, 14, 16}) {
      FusionEvalOptions o = f.options;
      o.methods = {"lidar"};
      if (bits == 11) o.methods = {"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
      o.draco_bits = bits;
      const FusionEvalResult r = RunOne(c, f.grid, o, "compression draco " + std::to_string(bits));
      j["runs"].push_back(nlohmann::json::parse(aggregation::FusionEvalToJson(r, o)));
      for (const auto& me : r.methods) {
        char buf[160];
        const std::string name = me.method == "lidar" ? "lidar (Draco " + std::to_string(bits) + " bits)" : me.method;
        std::snprintf(buf, sizeof buf, "| %s | %.0f | %.1f | %.1f |\n", name.c_str(), me.bytes_per_message, 100 * me.all.ap50.ap,
                      100 * me.all.ap70.ap);
        md << buf;
        const perception::RatePoint p{me.bytes_per_message, 100 * me.all.ap70.ap, me.method == "lidar" ? std::to_string(bits) + " bits" : ""};
        if (me.method == "lidar") lidar.points.push_back(p);
        else if (me.method == "v2vnet") v2v.points.push_back({p.bytes, p.accuracy, "float32"});
        else if (me.method == "v2vnet+codec") v2v.points.push_back({p.bytes, p.accuracy, "learned codec"});
        else if (me.method == "output") out.points.push_back({p.bytes, p.accuracy, "detections"});
        else if (me.method == "nofusion") refs.push_back({"No Fusion", 100 * me.all.ap70.ap});
      }
    }
    Check(WriteFileAtomically((dir / "compression.json").string(), j.dump(1) + "\n"));
    Check(WriteFileAtomically((dir / "compression.md").string(), md.str()));
    Check(perception::WriteRateAccuracyPng({v2v, lidar, out}, refs, "AP@0.7 (%)", (dir / "compression.png").string()));
    std::printf("%swrote %s/compression.{json,md,png}\n", md.str().c_str(), f.out_dir.c_str());
  }
}

void AddFusionBench(CLI::App* bench, const GlobalOptions& g) {
  auto* cmd = bench->add_subcommand("fusion", "V2VNet at the receiver on one core: aggregation of 0..6 real feature maps + output network, vs No Fusion");
  auto o = std::make_shared<aggregation::FusionBenchOptions>();
  auto out = std::make_shared<std::string>("docs/bench/fusion.json");
  cmd->add_option("--backbone", o->backbone_weights, "single-vehicle model.pt")->capture_default_str();
  cmd->add_option("--fusion-weights", o->fusion_weights, "V2VNet model.pt")->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--reps", o->reps, "repetitions per measurement (median reported)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_flag("--full-graph", o->full_graph, "also time the full graph (every node updated) with the same weights");
  cmd->add_option("--compare-weights", o->compare_weights,
                  "also time the aggregation with this V2VNet model.pt against --fusion-weights, alternating in the same process");
  cmd->add_option("--out", *out, "JSON report")->capture_default_str();
  cmd->callback([&g, o, out] {
    const sim::SimConfig c = LoadSimConfigOrThrow(g);
    for (const std::string& w : {o->backbone_weights, o->fusion_weights, o->compare_weights})
      if (!w.empty() && !fs::exists(ResolveModelPath(w))) throw CommandError("weights not found: " + w);
    auto r = aggregation::BenchFusion(c, LoadGridOrThrow(g), *o);
    Check(r.status());
    nlohmann::json j;
    j["threads"] = o->threads;
    j["reps"] = o->reps;
    j["rounds"] = r->rounds;
    j["model_full_graph"] = r->model_full_graph;
    j["nofusion"] = {{"ms_output_network", r->ms_nofusion_output_network}, {"ms_decode", r->ms_nofusion_decode}};
    std::printf("No Fusion: output network %.1f ms, decode %.1f ms (%d thread(s), median of %d)\n", r->ms_nofusion_output_network,
                r->ms_nofusion_decode, o->threads, o->reps);
    const bool compare = !o->compare_weights.empty();
    if (compare) j["compare_weights"] = o->compare_weights;
    std::printf("| senders | aggregation ms | output network ms | decode ms | total ms | vs No Fusion | aggregation, messages on the whole map ms |%s%s\n|---|---|---|---|---|---|---|%s%s\n",
                o->full_graph ? " full-graph aggregation ms |" : "", compare ? " aggregation paired: these / --compare-weights ms |" : "",
                o->full_graph ? "---|" : "", compare ? "---|" : "");
    const double base = r->ms_nofusion_output_network + r->ms_nofusion_decode;
    for (const auto& row : r->rows) {
      const double total = row.ms_aggregation + row.ms_output_network + row.ms_decode;
      std::printf("| %d | %.1f | %.1f | %.1f | %.1f | %.2fx | %.1f |", row.senders, row.ms_aggregation, row.ms_output_network, row.ms_decode,
                  total, total / std::max(base, 1e-9), row.ms_aggregation_whole_map);
      if (o->full_graph) std::printf(" %.1f |", row.ms_full_graph_aggregation);
      if (compare) std::printf(" %.1f / %.1f |", row.ms_aggregation_paired, row.ms_aggregation_compare);
      std::printf("\n");
      j["rows"].push_back({{"senders", row.senders}, {"ms_aggregation", row.ms_aggregation}, {"ms_output_network", row.ms_output_network},
                           {"ms_decode", row.ms_decode}, {"ms_total", total}, {"ms_aggregation_whole_map", row.ms_aggregation_whole_map}, {"ratio_vs_nofusion", total / std::max(base, 1e-9)},
                           {"ms_full_graph_aggregation", row.ms_full_graph_aggregation}});
      if (compare) {
        j["rows"].back()["ms_aggregation_paired"] = row.ms_aggregation_paired;
        j["rows"].back()["ms_aggregation_compare"] = row.ms_aggregation_compare;
      }
    }
    j["host"] = HostJson();
    if (!out->empty()) Check(WriteFileAtomically(*out, j.dump(1) + "\n"));
  });
}

}  // namespace v2v::cli
