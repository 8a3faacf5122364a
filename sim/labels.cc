#include "sim/labels.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace v2v::sim {

RotatedBox OwnFootprint(const Scene& scene, int actor) {
  const VehicleShape& shape = scene.actors[static_cast<size_t>(actor)].shape;
  return RotatedBox{Eigen::Vector2d::Zero(), shape.length, shape.width, 0.0};
}

FrameLabels LabelFrame(const Scene& scene, int frame, int ego, const std::vector<int>& sdvs, const EvalRegion& region) {
  FrameLabels out;
  out.seed = scene.seed;
  out.frame = frame;
  out.ego = ego;
  out.sdvs = sdvs;
  out.time = scene.SweepStart(ego, frame);
  out.ego_pose = scene.actors[static_cast<size_t>(ego)].track.PoseAt(out.time);
  const Se2 world_to_ego = out.ego_pose.inverse();
  out.ego_box = OwnFootprint(scene, ego);
  for (const Actor& a : scene.actors) {
    if (a.id == ego) continue;
    const Se2 pose = a.track.PoseAt(out.time);
    const Eigen::Vector2d c = world_to_ego * pose.translation();
    if (!region.Contains(c)) continue;
    ObjectLabel l;
    l.actor = a.id;
    l.cls = a.shape.cls;
    l.parked = a.parked;
    l.is_sdv = std::find(sdvs.begin(), sdvs.end(), a.id) != sdvs.end();
    l.box = RotatedBox{pose.translation(), a.shape.length, a.shape.width, pose.heading()}.Transformed(world_to_ego);
    l.height = a.shape.height;
    l.velocity = world_to_ego.rotation() * a.track.VelocityAt(out.time);
    for (int i = 0; i < kNumPastPoses; ++i) {
      l.past[static_cast<size_t>(i)] =
          world_to_ego * a.track.PoseAt(out.time - SimDuration::Milliseconds(100 * (i + 1))).translation();
    }
    for (int i = 0; i < kNumWaypoints; ++i) {
      l.future.waypoints[static_cast<size_t>(i)] =
          world_to_ego * a.track.PoseAt(out.time + WaypointStep() * (i + 1)).translation();
    }
    out.objects.push_back(l);
  }
  return out;
}

void AttachVisibility(FrameLabels& labels, const std::vector<std::vector<int>>& counts) {
  for (ObjectLabel& o : labels.objects) {
    o.points_ego = 0;
    o.points_any = 0;
    for (size_t i = 0; i < labels.sdvs.size() && i < counts.size(); ++i) {
      const int n = static_cast<size_t>(o.actor) < counts[i].size() ? counts[i][static_cast<size_t>(o.actor)] : 0;
      if (labels.sdvs[i] == labels.ego) o.points_ego = n;
      o.points_any = std::max(o.points_any, n);
    }
  }
}

std::string LabelsToJson(const FrameLabels& labels) {
  using nlohmann::json;
  json j;
  j["seed"] = labels.seed;
  j["frame"] = labels.frame;
  j["ego"] = labels.ego;
  j["time_ns"] = labels.time.ns();
  j["ego_pose"] = {{"x", labels.ego_pose.x()}, {"y", labels.ego_pose.y()}, {"heading", labels.ego_pose.heading()}};
  j["ego_box"] = {{"x", labels.ego_box.center.x()}, {"y", labels.ego_box.center.y()}, {"length", labels.ego_box.length},
                  {"width", labels.ego_box.width}, {"heading", labels.ego_box.heading}};
  j["sdvs"] = labels.sdvs;
  json objs = json::array();
  for (const ObjectLabel& o : labels.objects) {
    json ob;
    ob["actor"] = o.actor;
    ob["class"] = VehicleClassName(o.cls);
    ob["parked"] = o.parked;
    ob["is_sdv"] = o.is_sdv;
    ob["box"] = {{"x", o.box.center.x()}, {"y", o.box.center.y()}, {"length", o.box.length},
                 {"width", o.box.width}, {"heading", o.box.heading}, {"height", o.height}};
    ob["velocity"] = {o.velocity.x(), o.velocity.y()};
    json past = json::array(), fut = json::array();
    for (const auto& p : o.past) past.push_back({p.x(), p.y()});
    for (const auto& p : o.future.waypoints) fut.push_back({p.x(), p.y()});
    ob["past"] = past;
    ob["future"] = fut;
    if (o.points_ego >= 0) ob["points_ego"] = o.points_ego;
    if (o.points_any >= 0) ob["points_any"] = o.points_any;
    objs.push_back(ob);
  }
  j["objects"] = objs;
  return j.dump(1);
}

}  // namespace v2v::sim
