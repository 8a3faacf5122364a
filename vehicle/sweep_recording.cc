#include "vehicle/sweep_recording.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"
#include "core/se3.h"
#include "sim/pcd_export.h"
#include "vehicle/sim_sensor_source.h"

namespace v2v::vehicle {
namespace {

constexpr const char* kIndex = "sweeps.txt";
constexpr const char* kMagic = "v2v-sweeps";
constexpr int32_t kHitUnknown = -3;  // a node's sweep carries no ground truth
constexpr size_t kMaxSweeps = 100'000;

std::string SweepFile(int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "sweep_%06d.pcd", frame);
  return name;
}

}  // namespace

StatusOr<std::unique_ptr<SweepRecordingWriter>> SweepRecordingWriter::Create(const std::string& dir, int64_t period_ns,
                                                                             double length, double width) {
  namespace fs = std::filesystem;
  if (period_ns <= 0) return InvalidArgumentError("recording: the sweep period must be > 0");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError("cannot create " + dir + ": " + ec.message());
  if (fs::exists(fs::path(dir) / kIndex)) return FailedPreconditionError(dir + " already holds a sweep recording");
  std::unique_ptr<SweepRecordingWriter> w(new SweepRecordingWriter());
  w->dir_ = dir, w->period_ns_ = period_ns, w->length_ = length, w->width_ = width;
  return w;
}

Status SweepRecordingWriter::Add(int frame, const runtime::SensorSweep& s, bool scheduled) {
  namespace fs = std::filesystem;
  if (lines_.size() >= kMaxSweeps) return OutOfRangeError("recording: more than " + std::to_string(kMaxSweeps) + " sweeps");
  sim::LidarSweep l;
  l.start = SimTime::FromNanoseconds(s.start_ns);
  l.pose = Se3::FromSe2(s.pose);
  l.points.reserve(s.points.size());
  for (const runtime::SensorPoint& p : s.points) l.points.push_back({p.x, p.y, p.z, p.intensity, 0.0f, kHitUnknown});
  const std::string file = SweepFile(frame);
  V2V_RETURN_IF_ERROR(sim::WriteSweepPcd(l, (fs::path(dir_) / file).string()));
  std::ostringstream line;
  line.precision(17);
  line << "sweep " << frame << " " << s.start_ns << " " << s.pose.x() << " " << s.pose.y() << " " << s.pose.heading() << " "
       << file << "\n";
  lines_[frame] = line.str();
  if (scheduled && (!any_scheduled_ || frame < schedule_from_)) schedule_from_ = frame, any_scheduled_ = true;
  std::ostringstream index;
  index.precision(17);
  index << kMagic << " 1\nperiod_ns " << period_ns_ << "\nfootprint " << length_ << " " << width_ << "\nschedule_from "
        << schedule_from_ << "\n";
  for (const auto& [f, text] : lines_) index << text;
  return WriteFileAtomically((fs::path(dir_) / kIndex).string(), index.str());
}

Status WriteSweepRecording(const std::string& dir, const SweepRecording& r) {
  V2V_ASSIGN_OR_RETURN(auto w, SweepRecordingWriter::Create(dir, r.period_ns, r.length, r.width));
  for (const auto& [frame, s] : r.sweeps) V2V_RETURN_IF_ERROR(w->Add(frame, s, frame >= r.schedule_from));
  return Status::Ok();
}

StatusOr<SweepRecording> ReadSweepRecording(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::string index_path = (fs::path(dir) / kIndex).string();
  V2V_ASSIGN_OR_RETURN(const std::string text, ReadFile(index_path));
  SweepRecording r;
  std::istringstream lines(text);
  std::string line;
  int n = 0;
  bool magic = false, have_period = false, have_footprint = false;
  auto bad = [&](const std::string& why) { return DataLossError(index_path + ":" + std::to_string(n) + ": " + why); };
  while (std::getline(lines, line)) {
    ++n;
    std::istringstream in(line);
    std::string key;
    if (!(in >> key) || key[0] == '#') continue;
    if (!magic) {
      int version = 0;
      if (key != kMagic || !(in >> version) || version != 1) return bad("not a v2v sweep recording (expected 'v2v-sweeps 1')");
      magic = true;
    } else if (key == "period_ns") {
      if (!(in >> r.period_ns) || r.period_ns <= 0) return bad("period_ns must be a positive integer");
      have_period = true;
    } else if (key == "footprint") {
      if (!(in >> r.length >> r.width) || !(r.length > 0 && r.width > 0 && r.length < 100 && r.width < 100))
        return bad("footprint must be LENGTH WIDTH in metres, each in (0, 100)");
      have_footprint = true;
    } else if (key == "schedule_from") {
      if (!(in >> r.schedule_from)) return bad("schedule_from must be a frame index");
    } else if (key == "sweep") {
      int frame = 0;
      runtime::SensorSweep s;
      double x = 0, y = 0, heading = 0;
      std::string file;
      if (!(in >> frame >> s.start_ns >> x >> y >> heading >> file))
        return bad("expected 'sweep FRAME START_NS X Y HEADING FILE'");
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(heading)) return bad("pose is not finite");
      if (!r.sweeps.empty() && (frame <= r.sweeps.back().first || s.start_ns <= r.sweeps.back().second.start_ns))
        return bad("sweeps must be in increasing frame and start order");
      if (r.sweeps.size() >= kMaxSweeps) return bad("more than " + std::to_string(kMaxSweeps) + " sweeps");
      if (file.find("..") != std::string::npos || file.front() == '/') return bad("sweep files must lie in the recording");
      const StatusOr<sim::LidarSweep> pcd = sim::ReadSweepPcd((fs::path(dir) / file).string());
      if (!pcd.ok()) return bad(pcd.status().message());
      s.pose = Se2(x, y, heading);
      s.points.reserve(pcd->points.size());
      for (const sim::LidarPoint& p : pcd->points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return bad(file + " holds a non-finite point");
        s.points.push_back({p.x, p.y, p.z, p.intensity});
      }
      r.sweeps.emplace_back(frame, std::move(s));
    } else {
      return bad("unknown key '" + key + "'");
    }
  }
  if (!magic) return DataLossError(index_path + ": empty");
  if (!have_period || !have_footprint) return DataLossError(index_path + ": period_ns and footprint are required");
  bool any_scheduled = false;
  for (const auto& [frame, s] : r.sweeps) any_scheduled |= frame >= r.schedule_from;
  if (!any_scheduled) return DataLossError(index_path + ": no sweep at or after schedule_from " + std::to_string(r.schedule_from));
  return r;
}

StatusOr<SweepRecording> RecordSimSweeps(const sim::Scene& scene, int actor, int first_frame, int num_frames, int past,
                                         int threads, const std::function<void(int, int)>& progress) {
  if (past < 0 || past > first_frame)
    return InvalidArgumentError("record: " + std::to_string(past) + " earlier sweeps do not fit before frame " +
                                std::to_string(first_frame));
  V2V_ASSIGN_OR_RETURN(auto source, SimSensorSource::Create(scene, actor, first_frame - past, num_frames + past, threads));
  SweepRecording r;
  r.period_ns = source->SweepPeriodNs();
  const RotatedBox fp = source->EgoFootprint();
  r.length = fp.length, r.width = fp.width;
  r.schedule_from = first_frame;
  for (const runtime::SweepSlot& slot : source->Schedule()) {
    V2V_ASSIGN_OR_RETURN(runtime::SensorSweep s, source->Sweep(slot.start_ns));
    r.sweeps.emplace_back(slot.frame, std::move(s));
    if (progress) progress(static_cast<int>(r.sweeps.size()), num_frames + past);
  }
  return r;
}

std::vector<Setting> SimSweepRecordingSettings(SimSweepRecordingRequest& r) {
  return {
      Setting("seed", "--seed", "scenario (V2V-Sim snippet seed)", &r.seed),
      Setting("id", "--id", "the vehicle's actor id (as `v2v node --id`)", &r.id).Range(0, 1e9).Unset(-1),
      Setting("first_frame", "--first-frame", "first scheduled frame", &r.first_frame).Range(0, 1e6),
      Setting("frames", "--frames", "scheduled sweeps", &r.frames).Range(1, 1e6),
      Setting("past", "--past", "earlier sweeps recorded as the first ones' history", &r.past).Range(0, 16),
      Setting("sync_triggers", "--sync-triggers", "every SDV's LiDAR sweeps at the same instants (as `v2v fleet --sync-triggers`)",
              &r.sync_triggers),
      Setting("threads", "--threads", "ray-casting threads", &r.threads).Range(1, 64),
      Setting("out", "--out", "directory to write (created; must not hold a recording)", &r.out),
  };
}

StatusOr<SweepRecording> RecordSimSweepsTo(sim::SimConfig config, const SimSweepRecordingRequest& r,
                                           const std::function<void(int, int)>& progress) {
  SimSweepRecordingRequest checked = r;  // the settings bind mutable fields
  if (const std::string e = FirstSettingError(SimSweepRecordingSettings(checked)); !e.empty()) return InvalidArgumentError("record: " + e);
  if (r.id < 0) return InvalidArgumentError("record: which vehicle (an actor id) is not set");
  if (r.sync_triggers) config.sdv.max_trigger_offset_s = 0;
  const sim::Scene scene = sim::GenerateScene(config, r.seed);
  V2V_ASSIGN_OR_RETURN(SweepRecording rec, RecordSimSweeps(scene, r.id, r.first_frame, r.frames, r.past, r.threads, progress));
  V2V_RETURN_IF_ERROR(WriteSweepRecording(r.out, rec));
  return rec;
}

std::unique_ptr<runtime::RecordedSensorSource> ReplaySource(SweepRecording r) {
  std::vector<runtime::SweepSlot> schedule;
  std::vector<runtime::SensorSweep> sweeps;
  for (auto& [frame, s] : r.sweeps) {
    if (frame >= r.schedule_from) schedule.push_back({frame, s.start_ns});
    sweeps.push_back(std::move(s));
  }
  return std::make_unique<runtime::RecordedSensorSource>(r.period_ns, std::move(schedule), std::move(sweeps), r.Footprint());
}


StatusOr<std::unique_ptr<RecordingSensorSource>> RecordingSensorSource::Create(runtime::SensorSource& inner,
                                                                               const std::string& dir) {
  const RotatedBox fp = inner.EgoFootprint();
  std::unique_ptr<RecordingSensorSource> r(new RecordingSensorSource());
  r->inner_ = &inner;
  V2V_ASSIGN_OR_RETURN(r->writer_, SweepRecordingWriter::Create(dir, inner.SweepPeriodNs(), fp.length, fp.width));
  return r;
}

StatusOr<runtime::SensorSweep> RecordingSensorSource::Sweep(int64_t start_ns) {
  StatusOr<runtime::SensorSweep> s = inner_->Sweep(start_ns);
  if (!s.ok() || !status_.ok()) return s;
  // Its frame: the nearest slot's, moved by the periods between them (the latest slots first).
  const std::vector<runtime::SweepSlot>& slots = inner_->Schedule();
  const int64_t period = inner_->SweepPeriodNs();
  int frame = 0;
  bool scheduled = false;
  int64_t best = -1;
  for (auto it = slots.rbegin(); it != slots.rend(); ++it) {
    const int64_t d = std::llabs(it->start_ns - s->start_ns);
    if (best >= 0 && d > best) break;  // starts increase: moving away
    best = d;
    frame = it->frame + static_cast<int>(std::llround(static_cast<double>(s->start_ns - it->start_ns) / static_cast<double>(period)));
    scheduled = d <= period / 2;
  }
  if (best < 0) return s;  // nothing scheduled yet: no frame to give it
  status_ = writer_->Add(frame, *s, scheduled);
  return s;
}

std::vector<std::pair<std::string, uint64_t>> RecordingSensorSource::Rejections() const {
  std::vector<std::pair<std::string, uint64_t>> v = inner_->Rejections();
  if (!status_.ok()) v.emplace_back("record_failed", 1);
  return v;
}

}  // namespace v2v::vehicle
