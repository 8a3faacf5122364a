// `v2v inspect FILE` (a bitstream's header and stats) and `v2v bench codec` (message sizes,
// ratios, coding times, entropy-coder overhead, Draco on real sweeps: compression/codec_bench.h,
// on the test split's z and sweeps). Torch stays behind compression/learned/learned_codec.h and
// perception/train/feature_maps.h.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "compression/bitstream_container.h"
#include "compression/codec_bench.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "core/model_paths.h"
#include "perception/rate_plot_inputs.h"
#include "perception/train/codec_bench_run.h"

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
  perception::CodecBenchRunOptions options;
  std::string out = "docs/bench/codec.json";
};

void RunBenchCodec(const GlobalOptions& g, BenchCodecArgs a) {
  StagedProgress bar;
  a.options.progress = [&](const std::string& stage, int done, int total) { bar.Update(stage, done, total); };
  auto j = perception::RunCodecBench(LoadSimConfigOrThrow(g), LoadGridOrThrow(g), a.options);
  bar.Finish();
  Check(j.status());
  std::printf("\n");
  EmitBenchReport(*j, compression::CodecSuiteTable(*j), a.out);
}

void RunPlotRate(const std::vector<std::string>& inputs, const std::string& metric, const std::string& out) {
  auto c = perception::RateCurvesOfEvalFiles(inputs, metric);
  Check(c.status());
  Check(perception::WriteRateAccuracyPng(c->series, c->references, metric == "ap70" ? "AP@0.7 (%)" : "AP@0.5 (%)", out));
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
    cmd->add_option("--snippets", a->options.snippets, "test snippets")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--frame-stride", a->options.frame_stride, "frames between samples")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--weights", a->options.weights, "pretrained network (model.pt)")->capture_default_str();
    cmd->add_option("--codec-weights", a->options.codec_weights, "learned codec (model.pt); skipped if missing")->capture_default_str();
    cmd->add_option("--link-mbps", a->options.link_mbps, "link rate for the air-time column")->capture_default_str()->check(CLI::PositiveNumber);
    cmd->add_option("--out", a->out, "JSON output")->capture_default_str();
    cmd->add_option("--dump-dir", a->options.dump_dir, "also write each codec's first message (NAME.v2vb) here");
    cmd->callback([&g, a] { RunBenchCodec(g, *a); });
  }
}

}  // namespace v2v::cli
