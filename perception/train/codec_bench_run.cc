#include "perception/train/codec_bench_run.h"

#include <filesystem>
#include <memory>

#include "compression/codec_bench.h"
#include "compression/learned/learned_codec.h"
#include "core/model_paths.h"
#include "core/setting_json.h"
#include "perception/train/feature_maps.h"

namespace v2v::perception {

std::vector<Setting> CodecBenchRunSettings(CodecBenchRunOptions& o) {
  return {
      Setting("snippets", "--snippets", "test snippets", &o.snippets).Range(1, 1e6),
      Setting("frame_stride", "--frame-stride", "frames between samples", &o.frame_stride).Range(1, 1e6),
      Setting("weights", "--weights", "pretrained network (model.pt)", &o.weights),
      Setting("codec_weights", "--codec-weights", "learned codec (model.pt); skipped if missing", &o.codec_weights),
      Setting("codec_budget_bytes", "--codec-budget",
              "also bench the learned codec's rate-targeted form at this many bytes per message (learned_sparse); 0: not",
              &o.codec_budget_bytes)
          .Range(0, 65535),
      Setting("link_mbps", "--link-mbps", "link rate for the air-time column", &o.link_mbps).Range(1e-6, 1e6),
      Setting("dump_dir", "--dump-dir", "also write each codec's first message (NAME.v2vb) here", &o.dump_dir),
      Setting("accuracy_split", "--accuracy-split",
              "also score the shipped V2VNet on raw z and through its codec at --codec-budget on this split (val, test, or test2: "
              "held out, score it once per frozen recipe): the AP loss with its 95 % interval (about 75 s on val)",
              &o.accuracy_split),
      Setting("accuracy_snippets", "--accuracy-snippets", "snippets of --accuracy-split (every 25th frame)", &o.accuracy_snippets)
          .Range(1, 1e6),
  };
}

StatusOr<nlohmann::json> RunCodecBench(const sim::SimConfig& c, const BevGrid& g, const CodecBenchRunOptions& o) {
  if (!std::filesystem::exists(ResolveModelPath(o.weights))) return NotFoundError("weights not found: " + o.weights);
  const int per = (c.NumFrames() - c.dataset.first_frame + o.frame_stride - 1) / o.frame_stride;
  V2V_ASSIGN_OR_RETURN(const std::vector<FrameFeatures> frames,
                       ComputeFeatureMaps(c, g, o.weights, sim::Split::kTest, o.snippets, o.frame_stride, 2, [&](int d, int) {
                         if (o.progress) o.progress("features (test split)", d, o.snippets * per);
                       }));
  compression::SetTorchThreads(1);  // coding times on one core
  std::vector<std::unique_ptr<compression::FeatureCodec>> owned;
  owned.push_back(compression::MakeRawCodec());
  owned.push_back(compression::MakeQuantZstdCodec(3));
  std::vector<compression::NamedFeatureCodec> codecs{{"raw", owned[0].get(), {}}, {"quantzstd", owned[1].get(), {}}};
  const bool learned = std::filesystem::exists(ResolveModelPath(o.codec_weights));
  bool context = false;
  if (learned) {
    V2V_ASSIGN_OR_RETURN(std::unique_ptr<compression::LearnedCodec> l, compression::LoadLearnedCodec(ResolveModelPath(o.codec_weights)));
    compression::LearnedCodec* codec = l.get();
    context = codec->shape().context;
    codecs.push_back({"learned", codec, [codec](const compression::FeatureMap& z) { return codec->IdealBits(z); }});
    owned.push_back(std::move(l));
    if (o.codec_budget_bytes > 0) {
      V2V_ASSIGN_OR_RETURN(std::unique_ptr<compression::LearnedCodec> sparse,
                           compression::LoadLearnedCodec(ResolveModelPath(o.codec_weights)));
      sparse->SetByteBudget(static_cast<size_t>(o.codec_budget_bytes));
      codecs.push_back({"learned_sparse", sparse.get(), {}});
      owned.push_back(std::move(sparse));
    }
  }
  std::vector<const compression::FeatureMap*> maps;
  std::vector<const std::vector<compression::LidarPoint>*> sweeps;
  for (const FrameFeatures& f : frames) maps.push_back(&f.z), sweeps.push_back(&f.sweep);
  compression::CodecSuiteOptions so;
  so.link_mbps = o.link_mbps;
  so.dump_dir = o.dump_dir;
  so.progress = o.progress;
  V2V_ASSIGN_OR_RETURN(nlohmann::json j, compression::BenchCodecSuite(codecs, maps, sweeps, so));
  j["split"] = "test";
  CodecBenchRunOptions settings_of = o;  // the settings bind mutable fields
  j["options"] = SettingsToJson(CodecBenchRunSettings(settings_of));
  if (learned) {
    j["codec_weights"] = o.codec_weights;
    j["codec_context"] = context;  // the checkerboard context (compression/learned/hyperprior_net.h)
  }
  return j;
}

}  // namespace v2v::perception
