#include "sim/frame_export.h"

#include <unistd.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "sim/labels.h"
#include "sim/pcd_export.h"
#include "sim/sdv_selection.h"

namespace v2v::sim {

std::vector<Setting> SdvFrameSettings(SdvFrameOptions& o) {
  return {
      Setting("seed", "--seed", "snippet seed (default: first seed of the test split)", &o.seed).Range(0, 9.2e18).Unset(-1),
      Setting("frame", "--frame", "frame index within the 25 s snippet (10 Hz)", &o.frame).Range(0, 1e6),
      Setting("max_sdvs", "--sdvs", "SDVs besides the ego (default: every candidate within 70 m)", &o.max_sdvs).Range(0, 1e6).Unset(-1),
      Setting("threads", "--threads", "ray-casting threads", &o.threads).Range(1, 64),
  };
}

StatusOr<SdvFrame> CastSdvFrame(const SimConfig& config, const SdvFrameOptions& o, const std::function<void(int, int)>& progress) {
  if (o.frame < 0 || o.frame >= config.NumFrames())
    return OutOfRangeError("--frame must be in [0, " + std::to_string(config.NumFrames()) + "), got " + std::to_string(o.frame));
  const uint64_t seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : config.dataset.test.first_seed;
  SdvFrame f{GenerateScene(config, seed), o.frame, {}, {}};
  f.sdvs = SelectSdvs(f.scene, o.frame, 1.0, o.max_sdvs);
  const RayCaster caster(f.scene);
  for (int id : f.sdvs) {
    f.sweeps.push_back(caster.CastFrame(id, o.frame, o.threads));
    if (progress) progress(static_cast<int>(f.sweeps.size()), static_cast<int>(f.sdvs.size()));
  }
  return f;
}

Status ExportFrame(const SimConfig& config, const Scene& scene, int frame, const std::vector<int>& sdvs,
                   const std::vector<LidarSweep>& sweeps, const std::string& out_dir) {
  namespace fs = std::filesystem;
  if (sdvs.empty() || sdvs.size() != sweeps.size()) return InvalidArgumentError("export: one sweep per SDV, at least one");
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !(fs::is_directory(out_dir, ec) && fs::is_empty(out_dir, ec)))
    return FailedPreconditionError(out_dir + " exists and is not an empty directory");
  const fs::path target = fs::absolute(out_dir);
  const fs::path staging = target.string() + ".partial-" + std::to_string(::getpid());
  fs::create_directories(staging, ec);
  if (ec) return IoError("cannot create " + staging.string() + ": " + ec.message());
  auto write_all = [&]() -> Status {
    FrameLabels labels = LabelFrame(scene, frame, sdvs[0], sdvs);
    std::vector<std::vector<int>> counts;
    for (const LidarSweep& s : sweeps) counts.push_back(PointsPerActor(s, scene.actors.size()));
    AttachVisibility(labels, counts);
    for (const LidarSweep& s : sweeps)
      V2V_RETURN_IF_ERROR(WriteSweepPcd(s, (staging / ("sweep_sdv" + std::to_string(s.sdv) + ".pcd")).string()));
    V2V_RETURN_IF_ERROR(WriteFileAtomically((staging / "labels.json").string(), LabelsToJson(labels)));
    V2V_RETURN_IF_ERROR(WriteFileAtomically((staging / "config.json").string(), SimConfigToJsonText(config)));
    std::error_code e;
    if (fs::exists(target, e)) fs::remove(target, e);  // the empty directory checked above
    fs::rename(staging, target, e);
    if (e) return IoError("cannot move " + staging.string() + " to " + target.string() + ": " + e.message());
    return Status::Ok();
  };
  const Status s = write_all();
  if (!s.ok()) fs::remove_all(staging, ec);
  return s;
}

StatusOr<SdvFrame> CastAndExportFrame(const SimConfig& config, const SdvFrameOptions& o, const std::string& out_dir,
                                      const std::function<void(int, int)>& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !(fs::is_directory(out_dir, ec) && fs::is_empty(out_dir, ec)))
    return FailedPreconditionError(out_dir + " exists and is not an empty directory");  // before the ray casting
  V2V_ASSIGN_OR_RETURN(SdvFrame f, CastSdvFrame(config, o, progress));
  V2V_RETURN_IF_ERROR(ExportFrame(config, f.scene, f.frame, f.sdvs, f.sweeps, out_dir));
  return f;
}

}  // namespace v2v::sim
