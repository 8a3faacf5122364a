// `v2v inspect FILE` (a bitstream's header and stats) and `v2v bench codec` (message sizes,
// ratios, coding times, entropy-coder overhead, Draco on real sweeps). Torch stays behind
// compression/learned/learned_codec.h and perception/train/feature_maps.h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_map>

#include "cli/commands.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "compression/bitstream_container.h"
#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "compression/learned/learned_codec.h"
#include "compression/rans_coder.h"
#include "core/atomic_file.h"
#include "core/crc32c.h"
#include "core/model_paths.h"
#include "core/stats.h"
#include "perception/rate_plot.h"
#include "perception/train/feature_maps.h"

namespace v2v::cli {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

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

struct CodecStats {
  std::vector<double> bytes, enc_ms, dec_ms, ideal_bits;
};

nlohmann::json Summarise(const CodecStats& s, int64_t elements, double link_mbps) {
  const double mean = Mean(s.bytes);
  nlohmann::json j = {{"bytes_mean", mean},
                      {"bytes_p50", Quantile(s.bytes, 0.5)},
                      {"bytes_p95", Quantile(s.bytes, 0.95)},
                      {"bytes_max", Quantile(s.bytes, 1.0)},
                      {"bits_per_element", 8 * mean / elements},
                      {"ratio_vs_float32", 4.0 * elements / mean},
                      {"encode_ms", Mean(s.enc_ms)},
                      {"decode_ms", Mean(s.dec_ms)},
                      {"air_time_ms_at_link", 8 * mean / (link_mbps * 1e3)}};
  if (!s.ideal_bits.empty()) {
    double ideal = 0, actual = 0;
    for (size_t i = 0; i < s.bytes.size(); ++i) ideal += s.ideal_bits[i], actual += 8 * (s.bytes[i] - compression::kContainerHeaderBytes);
    j["rans_overhead_vs_ideal_pct"] = 100 * (actual / ideal - 1);
  }
  return j;
}

// Nearest original point of each decoded point (voxel hash; decoded points are near originals).
struct PointIndex {
  explicit PointIndex(const std::vector<compression::LidarPoint>& pts, double cell) : pts_(pts), cell_(cell) {
    for (size_t i = 0; i < pts.size(); ++i) map_[Key(pts[i], 0, 0, 0)].push_back(static_cast<int>(i));
  }
  double Nearest(const compression::LidarPoint& q) const {
    double best = 1e18;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          auto it = map_.find(Key(q, a, b, c));
          if (it == map_.end()) continue;
          for (int i : it->second) {
            const auto& p = pts_[static_cast<size_t>(i)];
            best = std::min<double>(best, std::hypot(p.x - q.x, p.y - q.y, p.z - q.z));
          }
        }
    return best;
  }
  int64_t Key(const compression::LidarPoint& p, int a, int b, int c) const {
    const int64_t x = static_cast<int64_t>(std::floor(p.x / cell_)) + a, y = static_cast<int64_t>(std::floor(p.y / cell_)) + b,
                  z = static_cast<int64_t>(std::floor(p.z / cell_)) + c;
    return (x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42);
  }
  const std::vector<compression::LidarPoint>& pts_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> map_;
};

nlohmann::json BenchRans() {
  // 64 discretised Gaussians (the learned codec's table family) and a realistic mix of
  // small and large scales; 4 M symbols.
  std::vector<compression::CdfTable> tables;
  std::vector<std::vector<double>> pmfs;
  for (int i = 0; i < 64; ++i) {
    const double s = 0.11 * std::pow(64 / 0.11, i / 63.0);
    const int r = static_cast<int>(std::ceil(6.5 * s)) + 1;
    std::vector<double> p(2 * r + 1);
    for (int k = -r; k <= r; ++k) p[k + r] = 0.5 * (std::erfc(-(k + 0.5) / (s * M_SQRT2)) - std::erfc(-(k - 0.5) / (s * M_SQRT2)));
    pmfs.push_back(p);
    tables.push_back(compression::MakeCdfTable(p, -r).value());
  }
  const int n = 4 << 20;
  std::mt19937_64 rng(1);
  std::vector<int32_t> v(n), idx(n);
  double ideal = 0, entropy = 0;
  for (int k = 0; k < n; ++k) {
    idx[k] = static_cast<int32_t>(std::min<uint64_t>(63, (rng() % 4096) < 3000 ? rng() % 8 : rng() % 64));
    std::discrete_distribution<int> d(pmfs[idx[k]].begin(), pmfs[idx[k]].end());
    v[k] = d(rng) + tables[idx[k]].offset;
    ideal += compression::IdealBits(v[k], tables[idx[k]]);
    entropy += -std::log2(std::max(1e-300, pmfs[idx[k]][v[k] - tables[idx[k]].offset]));
  }
  const auto t0 = Clock::now();
  auto bytes = compression::EncodeWithIndexes(v, idx, tables);
  const auto t1 = Clock::now();
  std::vector<int32_t> out;
  Check(compression::DecodeWithIndexes(bytes->data(), bytes->size(), idx, tables, &out));
  const auto t2 = Clock::now();
  if (out != v) throw CommandError("rANS round trip failed");
  return {{"symbols", n},
          {"bytes", bytes->size()},
          {"bits_per_symbol", 8.0 * bytes->size() / n},
          {"overhead_vs_table_bound_pct", 100 * (8.0 * bytes->size() / ideal - 1)},
          {"overhead_vs_true_entropy_pct", 100 * (8.0 * bytes->size() / entropy - 1)},
          {"encode_msymbols_per_s", n / Ms(t0, t1) / 1e3},
          {"decode_msymbols_per_s", n / Ms(t1, t2) / 1e3},
          {"encode_mb_per_s_int32", 4.0 * n / Ms(t0, t1) / 1e3},
          {"decode_mb_per_s_int32", 4.0 * n / Ms(t1, t2) / 1e3}};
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
  for (auto& [name, codec] : codecs) {
    CodecStats s;
    ProgressBar bar("codec " + name, static_cast<int>(frames->size()));
    int k = 0;
    for (const auto& f : *frames) {
      const auto t0 = Clock::now();
      auto bytes = codec->Encode(f.z);
      const auto t1 = Clock::now();
      Check(bytes.status());
      auto back = codec->Decode(bytes->data(), bytes->size());
      const auto t2 = Clock::now();
      Check(back.status());
      if (!a.dump_dir.empty() && k == 0) {
        std::filesystem::create_directories(a.dump_dir);
        std::ofstream(a.dump_dir + "/" + name + ".v2vb", std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
      }
      s.bytes.push_back(static_cast<double>(bytes->size()));
      s.enc_ms.push_back(Ms(t0, t1));
      s.dec_ms.push_back(Ms(t1, t2));
      if (codec.get() == learned) s.ideal_bits.push_back(*learned->IdealBits(f.z));
      bar.Update(++k);
    }
    bar.Finish();
    j["feature_codecs"][name] = Summarise(s, elements, a.link_mbps);
  }
  j["rans"] = BenchRans();
  for (int bits : {11, 14, 16}) {
    std::vector<double> bytes, enc, dec, err_mean, err_max, points;
    compression::DracoOptions o;
    o.position_bits = bits;
    ProgressBar bar("draco " + std::to_string(bits) + " bits", static_cast<int>(frames->size()));
    int k = 0;
    for (const auto& f : *frames) {
      const auto t0 = Clock::now();
      auto b = compression::EncodeLidarDraco(f.sweep, o);
      const auto t1 = Clock::now();
      Check(b.status());
      auto back = compression::DecodeLidarDraco(b->data(), b->size());
      const auto t2 = Clock::now();
      Check(back.status());
      bytes.push_back(static_cast<double>(b->size()));
      enc.push_back(Ms(t0, t1));
      dec.push_back(Ms(t1, t2));
      points.push_back(static_cast<double>(f.sweep.size()));
      const PointIndex index(f.sweep, 0.5);
      double sum = 0, mx = 0;
      for (const auto& q : *back) {
        const double e = index.Nearest(q);
        sum += e;
        mx = std::max(mx, e);
      }
      err_mean.push_back(back->empty() ? 0 : sum / back->size());
      err_max.push_back(mx);
      bar.Update(++k);
    }
    bar.Finish();
    const double pts = Mean(points), mb = Mean(bytes);
    j["draco"][std::to_string(bits) + "_bits"] = {{"points_mean", pts},
                                                  {"bytes_mean", mb},
                                                  {"bits_per_point", 8 * mb / pts},
                                                  {"ratio_vs_float32_xyzi", 16 * pts / mb},
                                                  {"encode_ms", Mean(enc)},
                                                  {"decode_ms", Mean(dec)},
                                                  {"error_mean_m", Mean(err_mean)},
                                                  {"error_max_m", Quantile(err_max, 1.0)},
                                                  {"air_time_ms_at_link", 8 * mb / (a.link_mbps * 1e3)}};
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
