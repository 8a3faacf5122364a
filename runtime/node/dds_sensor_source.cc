#include "runtime/node/dds_sensor_source.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <map>

#include "runtime/qos.h"

namespace v2v::runtime {

struct DdsSensorSource::Impl {
  DdsSensorOptions o;
  std::unique_ptr<Transport> transport;
  std::unique_ptr<Reader> clouds, odometry;
  StampOrder cloud_order, pose_order;
  std::map<int64_t, Se2> poses;                        // by stamp
  std::deque<std::pair<int64_t, std::vector<SensorPoint>>> pending;  // clouds waiting for a pose
  std::map<int64_t, SensorSweep> sweeps;               // by start
  std::vector<SweepSlot> schedule;
  bool any_sweep = false;  // since the cloud stream's (re)start
  int64_t first_start = 0;
  int first_frame = 0;
  Counters counters;

  void Reject(SensorInputReject r) { ++counters.rejected[static_cast<size_t>(r)]; }
  Status Subscribe();

  Se2 PoseAt(int64_t t) const {
    if (poses.empty()) return Se2(0, 0, 0);
    auto hi = poses.lower_bound(t);
    if (hi == poses.end()) return std::prev(hi)->second;
    if (hi->first == t || hi == poses.begin()) return hi->second;
    auto lo = std::prev(hi);
    const double u = static_cast<double>(t - lo->first) / static_cast<double>(hi->first - lo->first);
    return Se2::Interpolate(lo->second, hi->second, u);
  }

  Status TakePoses() {
    std::vector<Received> got;
    V2V_RETURN_IF_ERROR(odometry->Take(&got, 256).status());
    for (Received& r : got) {
      const auto* m = std::get_if<ros2::Odometry>(&r.message);
      if (m == nullptr) continue;
      Se2 pose;
      const SensorInputReject why = DecodeOdometry(*m, o.limits, &pose);
      if (why != SensorInputReject::kNone) {
        Reject(why);
        continue;
      }
      const int64_t stamp = ros2::NsFromTime(m->header.stamp);
      const StampOrder::Verdict v = pose_order.Check(stamp);
      if (v == StampOrder::Verdict::kOutOfOrder) {
        Reject(SensorInputReject::kOutOfOrder);
        continue;
      }
      if (v == StampOrder::Verdict::kRestart) poses.clear(), ++counters.restarts;
      poses[stamp] = pose;
      ++counters.poses;
    }
    if (!poses.empty()) poses.erase(poses.begin(), poses.lower_bound(poses.rbegin()->first - o.pose_history_ns));
    return Status::Ok();
  }

  Status TakeClouds() {
    std::vector<Received> got;
    V2V_RETURN_IF_ERROR(clouds->Take(&got, 16).status());
    for (Received& r : got) {
      const auto* m = std::get_if<ros2::PointCloud2>(&r.message);
      if (m == nullptr) continue;
      std::vector<SensorPoint> pts;
      const SensorInputReject why = DecodePointCloud2(*m, o.limits, &pts);
      if (why != SensorInputReject::kNone) {
        Reject(why);
        continue;
      }
      const int64_t stamp = ros2::NsFromTime(m->header.stamp);
      const StampOrder::Verdict v = cloud_order.Check(stamp);
      if (v == StampOrder::Verdict::kOutOfOrder) {
        Reject(SensorInputReject::kOutOfOrder);
        continue;
      }
      if (v == StampOrder::Verdict::kRestart) {  // sweep indexes go on increasing
        pending.clear(), sweeps.clear(), any_sweep = false, ++counters.restarts;
      }
      pending.emplace_back(stamp, std::move(pts));
    }
    return Status::Ok();
  }

  // Pending clouds whose stamp the pose history now covers become sweeps.
  std::vector<SweepSlot> Resolve() {
    std::vector<SweepSlot> fresh;
    while (!pending.empty()) {
      auto& [stamp, pts] = pending.front();
      // A pose at or before the stamp and one at or after it: the sweep's pose is interpolated,
      // never extrapolated. A cloud older than every pose will never have one.
      if (!poses.empty() && poses.begin()->first > stamp) {
        Reject(SensorInputReject::kNoPose);
        pending.pop_front();
        continue;
      }
      if (poses.empty() || poses.rbegin()->first < stamp) {
        if (pending.size() <= kMaxPendingClouds) break;
        Reject(SensorInputReject::kNoPose);
        pending.pop_front();
        continue;
      }
      SweepSlot slot{0, stamp};
      const int next = schedule.empty() ? 0 : schedule.back().frame + 1;
      if (any_sweep) {
        const int periods = static_cast<int>(std::llround(static_cast<double>(stamp - first_start) / static_cast<double>(o.period_ns)));
        slot.frame = std::max(next, first_frame + periods);
      } else {
        any_sweep = true;
        first_start = stamp;
        first_frame = slot.frame = next;
      }
      SensorSweep s{stamp, PoseAt(stamp), std::move(pts)};
      sweeps[stamp] = std::move(s);
      if (sweeps.size() > o.max_sweeps) sweeps.erase(sweeps.begin());
      schedule.push_back(slot);
      fresh.push_back(slot);
      ++counters.clouds;
      pending.pop_front();
    }
    return fresh;
  }
};

StatusOr<std::unique_ptr<DdsSensorSource>> DdsSensorSource::Create(const DdsSensorOptions& options) {
  if (options.period_ns <= 0) return InvalidArgumentError("dds sensor: the sweep period must be > 0");
  if (options.cloud_topic.empty() || options.odometry_topic.empty())
    return InvalidArgumentError("dds sensor: the cloud and odometry topics must be named");
  std::unique_ptr<DdsSensorSource> s(new DdsSensorSource());
  s->impl_ = std::make_unique<Impl>();
  Impl& m = *s->impl_;
  m.o = options;
  V2V_ASSIGN_OR_RETURN(m.transport, CreateTransport(options.vendor, options.transport));
  return s;
}

DdsSensorSource::~DdsSensorSource() = default;

Status DdsSensorSource::Impl::Subscribe() {
  QosProfile q = SensorStreamQos();  // best effort
  q.name = "ros2_sensor_data";
  q.deadline_ns = 0;
  // Deeper than rmw_qos_profile_sensor_data's 5 (depth is not matched between endpoints): a
  // node busy with a sweep for longer than half a second must not lose the clouds that came.
  q.history_depth = 10;
  q.max_samples = 12;
  V2V_ASSIGN_OR_RETURN(clouds, transport->CreateReader(TopicKind::kRos2PointCloud2, DdsTopicOfRos2(o.cloud_topic), q));
  q.history_depth = 64, q.max_samples = 64;  // odometry comes faster than sweeps
  V2V_ASSIGN_OR_RETURN(odometry, transport->CreateReader(TopicKind::kRos2Odometry, DdsTopicOfRos2(o.odometry_topic), q));
  return Status::Ok();
}

StatusOr<std::vector<SweepSlot>> DdsSensorSource::Poll() {
  if (!impl_->clouds) {
    V2V_RETURN_IF_ERROR(impl_->Subscribe());
  }
  V2V_RETURN_IF_ERROR(impl_->TakePoses());
  V2V_RETURN_IF_ERROR(impl_->TakeClouds());
  return impl_->Resolve();
}

bool DdsSensorSource::Matched() const {
  return impl_->clouds && impl_->clouds->GetStatus().matched > 0 && impl_->odometry->GetStatus().matched > 0;
}

int64_t DdsSensorSource::SweepPeriodNs() const { return impl_->o.period_ns; }
const std::vector<SweepSlot>& DdsSensorSource::Schedule() const { return impl_->schedule; }
Se2 DdsSensorSource::EgoPose(int64_t t_ns) const { return impl_->PoseAt(t_ns); }

StatusOr<SensorSweep> DdsSensorSource::Sweep(int64_t start_ns) {
  const SensorSweep* s = NearestSweep(impl_->sweeps, start_ns, impl_->o.period_ns);
  if (s == nullptr) return NotFoundError("dds sensor: no sweep starts within half a period of " + std::to_string(start_ns) + " ns");
  return *s;
}

RotatedBox DdsSensorSource::EgoFootprint() const { return impl_->o.footprint; }
const DdsSensorSource::Counters& DdsSensorSource::counters() const { return impl_->counters; }

std::vector<std::pair<std::string, uint64_t>> DdsSensorSource::Rejections() const {
  std::vector<std::pair<std::string, uint64_t>> v;
  for (int r = 1; r < kNumSensorInputRejects; ++r)
    if (const uint64_t n = impl_->counters.rejected[static_cast<size_t>(r)])
      v.emplace_back(SensorInputRejectName(static_cast<SensorInputReject>(r)), n);
  return v;
}

}  // namespace v2v::runtime
