// `v2v inspect FILE` (a bitstream's header and stats) and `v2v bench codec` (message sizes,
// ratios, coding times, entropy-coder overhead, Draco on real sweeps: compression/codec_bench.h,
// on the test split's z and sweeps). Torch stays behind compression/learned/learned_codec.h and
// perception/train/feature_maps.h.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "compression/bitstream_container.h"
#include "compression/codec_bench.h"
#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "core/atomic_file.h"
#include "core/crc32c.h"
#include "core/model_paths.h"
#include "perception/rate_plot.h"
#include "perception/train/feature_maps.h"

namespace v2v::cli {
namespace {

void RunInspect(const std::string& path, const std::string& codec_weights) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CommandError("cannot open " + path);
  const std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  compression::ContainerError e;
  auto v = compression::ParseContainer(b.data(), b.size(), &e);
  if (!v.ok()) throw CommandError(path + ": " + v.status().message());
  std::printf("%s", compression::DescribeContainer(*v, b.size()).c_str());
  if (v->header.codec == compression::CodecId::kLearnedHyperprior && !codec_weights.empty()) {
    auto codec = compression::LoadLearnedCodec(ResolveModelPath(codec_weights));
    Check(codec.status());
    auto m = (*codec)->Decode(b.data(), b.size());
    Check(m.status());
    double sum = 0, mx = 0;
    int64_t nonzero = 0;
    for (float x : m->data) sum += x, mx = std::max<double>(mx, x), nonzero += x != 0;
    std::printf("decoded    mean %.4f, max %.4f, %.1f %% non-zero\n", sum / m->data.size(), mx, 100.0 * nonzero / m->data.size());
    // The decoded floats' digest: what outside decoders (tests/package/) must reproduce.
    std::printf("decoded crc32c 0x%08x\n", Crc32c(reinterpret_cast<const uint8_t*>(m->data.data()), m->data.size() * sizeof(float)));
  }
}

struct BenchCodecArgs {
  int snippets = 10;
  int frame_stride = 50;
  std::string weights = "deploy/models/pretrain/model.pt";
  std::string codec_weights = "deploy/models/codec/model.pt";
  double link_mbps = 25;
  std::string out = "docs/bench/codec.json";
  std::string dump_dir;  // non-empty: write each codec's first message here (for `v2v inspect`)
};

void RunBenchCodec(const GlobalOptions& g, const BenchCodecArgs& a) {
  const sim::SimConfig config = LoadSimConfigOrThrow(g);
  if (!std::filesystem::exists(ResolveModelPath(a.weights))) throw CommandError("weights not found: " + a.weights);
  const perception::BevGrid grid = LoadGridOrThrow(g);
  const int per = (config.NumFrames() - config.dataset.first_frame + a.frame_stride - 1) / a.frame_stride;
  ProgressBar fbar("features (test split)", a.snippets * per);
  auto frames = perception::ComputeFeatureMaps(config, grid, a.weights, sim::Split::kTest, a.snippets, a.frame_stride, 2,
                                               [&](int d, int) { fbar.Update(d); });
  fbar.Finish();
  Check(frames.status());
  compression::SetTorchThreads(1);  // coding times on one core
  nlohmann::json j;
  j["frames"] = frames->size();
  j["split"] = "test";
  j["z_shape"] = {(*frames)[0].z.channels, (*frames)[0].z.height, (*frames)[0].z.width};
  const int64_t elements = (*frames)[0].z.Elements();
  j["z_float32_bytes"] = 4 * elements;
  j["link_mbps"] = a.link_mbps;
  std::vector<std::pair<std::string, std::unique_ptr<compression::FeatureCodec>>> codecs;
  codecs.emplace_back("raw", compression::MakeRawCodec());
  codecs.emplace_back("quantzstd", compression::MakeQuantZstdCodec(3));
  const compression::LearnedCodec* learned = nullptr;
  if (std::filesystem::exists(ResolveModelPath(a.codec_weights))) {
    auto c = compression::LoadLearnedCodec(ResolveModelPath(a.codec_weights));
    Check(c.status());
    learned = c->get();
    codecs.emplace_back("learned", std::move(*c));
    j["codec_weights"] = a.codec_weights;
  }
  std::vector<const compression::FeatureMap*> maps;
  std::vector<const std::vector<compression::LidarPoint>*> sweeps;
  for (const auto& f : *frames) maps.push_back(&f.z), sweeps.push_back(&f.sweep);
  for (auto& [name, codec] : codecs) {
    ProgressBar bar("codec " + name, static_cast<int>(frames->size()));
    compression::FeatureCodecBenchOptions o;
    o.link_mbps = a.link_mbps;
    o.progress = [&bar](int done) { bar.Update(done); };
    if (codec.get() == learned) o.ideal_bits = [learned](const compression::FeatureMap& z) { return learned->IdealBits(z); };
    std::vector<uint8_t> first;
    if (!a.dump_dir.empty()) o.first_message = &first;
    auto stats = compression::BenchFeatureCodec(*codec, maps, o);
    bar.Finish();
    Check(stats.status());
    j["feature_codecs"][name] = *stats;
    if (!a.dump_dir.empty()) {
      std::filesystem::create_directories(a.dump_dir);
      Check(WriteFileAtomically(a.dump_dir + "/" + name + ".v2vb", std::string(first.begin(), first.end())));
    }
  }
  auto rans = compression::BenchRans();
  Check(rans.status());
  j["rans"] = *rans;
  for (int bits : {11, 14, 16}) {
    ProgressBar bar("draco " + std::to_string(bits) + " bits", static_cast<int>(frames->size()));
    auto draco = compression::BenchDraco(sweeps, bits, a.link_mbps, [&bar](int done) { bar.Update(done); });
    bar.Finish();
    Check(draco.status());
    j["draco"][std::to_string(bits) + "_bits"] = *draco;
  }
  j["host"] = HostJson();
  Check(WriteFileAtomically(a.out, j.dump(1) + "\n"));
  std::printf("\nfeature codecs on %zu test frames (z %lld floats = %lld bytes), one core:\n", frames->size(),
              static_cast<long long>(elements), static_cast<long long>(4 * elements));
  std::printf("| codec | bytes/message (mean, p95) | bits/element | ratio vs float32 | encode ms | decode ms | air time @%.0f Mbps |\n|---|---|---|---|---|---|---|\n",
              a.link_mbps);
  for (auto& [name, s] : j["feature_codecs"].items())
    std::printf("| %s | %.0f, %.0f | %.4f | %.0fx | %.2f | %.2f | %.2f ms |\n", name.c_str(), s["bytes_mean"].get<double>(),
                s["bytes_p95"].get<double>(), s["bits_per_element"].get<double>(), s["ratio_vs_float32"].get<double>(),
                s["encode_ms"].get<double>(), s["decode_ms"].get<double>(), s["air_time_ms_at_link"].get<double>());
  if (j["feature_codecs"].contains("learned"))
    std::printf("learned codec rANS streams vs ideal code length of their tables: %+.3f %%\n",
                j["feature_codecs"]["learned"]["rans_overhead_vs_ideal_pct"].get<double>());
  const auto& r = j["rans"];
  std::printf("rANS: %.1f M symbols/s encode, %.1f M symbols/s decode; %+.3f %% vs table bound, %+.3f %% vs true entropy\n",
              r["encode_msymbols_per_s"].get<double>(), r["decode_msymbols_per_s"].get<double>(),
              r["overhead_vs_table_bound_pct"].get<double>(), r["overhead_vs_true_entropy_pct"].get<double>());
  std::printf("| Draco bits | points | bytes | bits/point | ratio vs float32 xyzi | encode ms | decode ms | mean / max error |\n|---|---|---|---|---|---|---|---|\n");
  for (auto& [name, d] : j["draco"].items())
    std::printf("| %s | %.0f | %.0f | %.2f | %.1fx | %.2f | %.2f | %.4f / %.4f m |\n", name.c_str(), d["points_mean"].get<double>(),
                d["bytes_mean"].get<double>(), d["bits_per_point"].get<double>(), d["ratio_vs_float32_xyzi"].get<double>(),
                d["encode_ms"].get<double>(), d["decode_ms"].get<double>(), d["error_mean_m"].get<double>(),
                d["error_max_m"].get<double>());
  std::printf("wrote %s\n", a.out.c_str());
}

// `v2v plot rate`: inputs are SERIES[:LABEL]=EVAL_JSON; files evaluated without a codec
// become reference lines.
void RunPlotRate(const std::vector<std::string>& inputs, const std::string& metric, const std::string& out) {
  std::vector<perception::RateSeries> series;
  std::vector<perception::RateReference> refs;
  for (const std::string& in : inputs) {
    const size_t eq = in.find('=');
    if (eq == std::string::npos) throw CommandError("expected SERIES[:LABEL]=FILE, got " + in);
    std::string name = in.substr(0, eq), label;
    const size_t colon = name.find(':');
    if (colon != std::string::npos) label = name.substr(colon + 1), name = name.substr(0, colon);
    std::ifstream f(in.substr(eq + 1));
    if (!f) throw CommandError("cannot open " + in.substr(eq + 1));
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(f);
    } catch (const std::exception& e) {
      throw CommandError(in.substr(eq + 1) + ": " + e.what());
    }
    if (!j.contains(metric)) throw CommandError(in.substr(eq + 1) + " has no " + metric);
    const double acc = j[metric].get<double>();
    if (!j.contains("codec")) {
      refs.push_back({name, acc});
      continue;
    }
    auto it = std::find_if(series.begin(), series.end(), [&](const auto& s) { return s.name == name; });
    if (it == series.end()) it = series.insert(series.end(), perception::RateSeries{name, {}});
    it->points.push_back({j["codec"]["bytes_per_message"].get<double>(), acc, label});
  }
  Check(perception::WriteRateAccuracyPng(series, refs, metric == "ap70" ? "AP@0.7 (%)" : "AP@0.5 (%)", out));
  std::printf("wrote %s\n", out.c_str());
}

}  // namespace

void AddCodecCommands(CLI::App& app, CLI::App* bench, const GlobalOptions& g) {
  {
    auto* cmd = app.add_subcommand("inspect", "print a coded message's container header, sections and rate");
    auto path = std::make_shared<std::string>();
    auto weights = std::make_shared<std::string>();
    cmd->add_option("file", *path, "bitstream file (V2VB container)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--codec-weights", *weights, "learned codec model.pt: also decode and summarise the features");
    cmd->callback([path, weights] { RunInspect(*path, *weights); });
  }
  {
    auto* plot = app.add_subcommand("plot", "pictures from result files");
    plot->require_subcommand(1);
    auto* cmd = plot->add_subcommand("rate", "rate-accuracy curve (PNG) from `v2v eval --codec ... --out` JSON files");
    auto inputs = std::make_shared<std::vector<std::string>>();
    auto metric = std::make_shared<std::string>("ap70");
    auto out = std::make_shared<std::string>("rate_accuracy.png");
    cmd->add_option("inputs", *inputs, "SERIES[:LABEL]=EVAL_JSON ... (files without a codec are reference lines)")->required();
    cmd->add_option("--metric", *metric, "ap50 or ap70")->capture_default_str()->check(CLI::IsMember({"ap50", "ap70"}));
    cmd->add_option("--out", *out, "PNG output")->capture_default_str();
    cmd->callback([inputs, metric, out] { RunPlotRate(*inputs, *metric, *out); });
  }
  {
    auto* cmd = bench->add_subcommand("codec", "feature codecs on real z, rANS throughput and overhead, Draco on real sweeps");
    auto a = std::make_shared<BenchCodecArgs>();
    cmd->add_option("--snippets", a->snippets, "test snippets")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--frame-stride", a->frame_stride, "frames between samples")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--weights", a->weights, "pretrained network (model.pt)")->capture_default_str();
    cmd->add_option("--codec-weights", a->codec_weights, "learned codec (model.pt); skipped if missing")->capture_default_str();
    cmd->add_option("--link-mbps", a->link_mbps, "link rate for the air-time column")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--out", a->out, "JSON output")->capture_default_str();
    cmd->add_option("--dump-dir", a->dump_dir, "also write each codec's first message (NAME.v2vb) here");
    cmd->callback([&g, a] { RunBenchCodec(g, *a); });
  }
}

}  // namespace v2v::cli
