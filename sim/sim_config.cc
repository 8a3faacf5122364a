#include "sim/sim_config.h"

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.h"

namespace v2v::sim {
namespace {

using nlohmann::json;

// One table of fields per options struct, walked by three visitors (validate, parse,
// write), so a key, its range and its default can never disagree between them.
template <typename V>
void VisitCity(CityOptions& o, V& v) {
  v("blocks_x", o.blocks_x, 1, 12);
  v("blocks_y", o.blocks_y, 1, 12);
  v("block_size_m", o.block_size_m, 60.0, 400.0);
  v("lanes_per_direction", o.lanes_per_direction, 1, 4);
  v("lane_width_m", o.lane_width_m, 2.5, 5.0);
  v("shoulder_m", o.shoulder_m, 0.0, 5.0);
  v("corner_radius_m", o.corner_radius_m, 1.0, 15.0);
  v("sidewalk_m", o.sidewalk_m, 0.5, 20.0);
  v("building_min_height_m", o.building_min_height_m, 2.0, 200.0);
  v("building_max_height_m", o.building_max_height_m, 2.0, 300.0);
  v("empty_lot_probability", o.empty_lot_probability, 0.0, 1.0);
  v("parked_probability", o.parked_probability, 0.0, 1.0);
}
template <typename V>
void VisitTraffic(TrafficOptions& o, V& v) {
  v("vehicles_per_km_lane", o.vehicles_per_km_lane, 0.0, 120.0);
  v("speed_min_mps", o.speed_min_mps, 1.0, 20.0);
  v("speed_max_mps", o.speed_max_mps, 1.0, 20.0);
  v("van_share", o.van_share, 0.0, 1.0);
  v("truck_share", o.truck_share, 0.0, 1.0);
  v("green_s", o.green_s, 2.0, 60.0);
  v("warmup_s", o.warmup_s, 0.0, 120.0);
}
template <typename V>
void VisitSnippet(SnippetOptions& o, V& v) {
  v("duration_s", o.duration_s, 1.0, 120.0);
  v("frame_rate_hz", o.frame_rate_hz, 1, 20);
}
template <typename V>
void VisitLidar(LidarOptions& o, V& v) {
  v("beams", o.beams, 1, 256);
  v("columns", o.columns, 16, 8192);
  v("fov_up_deg", o.fov_up_deg, -45.0, 45.0);
  v("fov_down_deg", o.fov_down_deg, -89.0, 45.0);
  v("rotation_hz", o.rotation_hz, 1.0, 40.0);
  v("max_range_m", o.max_range_m, 10.0, 500.0);
  v("min_range_m", o.min_range_m, 0.0, 10.0);
  v("mount_above_roof_m", o.mount_above_roof_m, 0.0, 2.0);
  v("range_noise_m", o.range_noise_m, 0.0, 1.0);
  v("dropout", o.dropout, 0.0, 0.99);
  v("rolling_shutter", o.rolling_shutter);
}
template <typename V>
void VisitSdv(SdvOptions& o, V& v) {
  v("candidate_radius_m", o.candidate_radius_m, 1.0, 500.0);
  v("max_trigger_offset_s", o.max_trigger_offset_s, 0.0, 1.0);
}
template <typename V>
void VisitSplit(SplitRange& o, V& v) {
  v("first_seed", o.first_seed);
  v("count", o.count, 0, 1000000);
}


// Validates ranges.
struct RangeCheck {
  std::string prefix;
  Status status;
  template <typename T>
  void operator()(const char* key, T& value, T lo, T hi) {
    if (!status.ok()) return;
    if (!(value >= lo && value <= hi)) {
      std::ostringstream m;
      m << prefix << key << " must be in [" << lo << ", " << hi << "], got " << value;
      status = InvalidArgumentError(m.str());
    }
  }
  template <typename T>
  void operator()(const char*, T&) {}
};

// Reads values from a JSON object, rejecting unknown keys and wrong types.
struct JsonReader {
  const json& object;
  std::string prefix;
  Status status;
  std::set<std::string> seen;

  template <typename T>
  void Read(const char* key, T& value) {
    if (!status.ok()) return;
    seen.insert(key);
    auto it = object.find(key);
    if (it == object.end()) return;
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) { status = InvalidArgumentError(prefix + key + " must be true or false"); return; }
      value = it->template get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer() && !it->is_number_unsigned()) {
        status = InvalidArgumentError(prefix + key + " must be an integer");
        return;
      }
      if (std::is_unsigned_v<T> && it->is_number_integer() && it->template get<int64_t>() < 0) {
        status = InvalidArgumentError(prefix + key + " must not be negative");
        return;
      }
      value = it->template get<T>();
    } else {
      if (!it->is_number()) { status = InvalidArgumentError(prefix + key + " must be a number"); return; }
      value = it->template get<T>();
    }
  }
  template <typename T>
  void operator()(const char* key, T& value, T, T) { Read(key, value); }
  template <typename T>
  void operator()(const char* key, T& value) { Read(key, value); }

  void RejectUnknown() {
    if (!status.ok()) return;
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (!seen.count(it.key())) {
        status = InvalidArgumentError("unknown config key " + prefix + it.key());
        return;
      }
    }
  }
};

struct JsonWriter {
  json& object;
  template <typename T>
  void operator()(const char* key, T& value, T, T) { object[key] = value; }
  template <typename T>
  void operator()(const char* key, T& value) { object[key] = value; }
};

template <typename Opt, typename Visit>
Status ReadSection(const json& parent, const std::string& prefix, const char* name, Opt& opt, Visit visit) {
  auto it = parent.find(name);
  if (it == parent.end()) return Status::Ok();
  if (!it->is_object()) return InvalidArgumentError(prefix + name + " must be an object");
  JsonReader r{*it, prefix + name + ".", Status::Ok(), {}};
  visit(opt, r);
  r.RejectUnknown();
  return r.status;
}

template <typename Opt, typename Visit>
Status CheckSection(const std::string& prefix, Opt opt, Visit visit) {
  RangeCheck c{prefix, Status::Ok()};
  visit(opt, c);
  return c.status;
}

#define V2V_VISITOR(fn) [](auto& o, auto& v) { fn(o, v); }

}  // namespace

Status Validate(const SimConfig& c) {
  V2V_RETURN_IF_ERROR(CheckSection("sim.city.", c.city, V2V_VISITOR(VisitCity)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.traffic.", c.traffic, V2V_VISITOR(VisitTraffic)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.snippet.", c.snippet, V2V_VISITOR(VisitSnippet)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.lidar.", c.lidar, V2V_VISITOR(VisitLidar)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.sdv.", c.sdv, V2V_VISITOR(VisitSdv)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.dataset.train.", c.dataset.train, V2V_VISITOR(VisitSplit)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.dataset.val.", c.dataset.val, V2V_VISITOR(VisitSplit)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.dataset.test.", c.dataset.test, V2V_VISITOR(VisitSplit)));
  V2V_RETURN_IF_ERROR(CheckSection("sim.dataset.test2.", c.dataset.test2, V2V_VISITOR(VisitSplit)));
  if (c.city.building_min_height_m > c.city.building_max_height_m)
    return InvalidArgumentError("sim.city.building_min_height_m must not exceed building_max_height_m");
  if (c.traffic.speed_min_mps > c.traffic.speed_max_mps)
    return InvalidArgumentError("sim.traffic.speed_min_mps must not exceed speed_max_mps");
  if (c.traffic.van_share + c.traffic.truck_share > 1.0)
    return InvalidArgumentError("sim.traffic.van_share + truck_share must not exceed 1");
  if (c.lidar.fov_down_deg >= c.lidar.fov_up_deg)
    return InvalidArgumentError("sim.lidar.fov_down_deg must be below fov_up_deg");
  if (c.lidar.min_range_m >= c.lidar.max_range_m)
    return InvalidArgumentError("sim.lidar.min_range_m must be below max_range_m");
  const double road_half = c.city.lanes_per_direction * c.city.lane_width_m + c.city.shoulder_m;
  if (c.city.block_size_m < 2.0 * (road_half + c.city.corner_radius_m) + 30.0)
    return InvalidArgumentError("sim.city.block_size_m is too small for the road width (need >= " +
                                std::to_string(2.0 * (road_half + c.city.corner_radius_m) + 30.0) + ")");
  if (c.dataset.frame_stride < 1) return InvalidArgumentError("sim.dataset.frame_stride must be >= 1");
  if (c.dataset.first_frame < 0 || c.dataset.first_frame >= c.NumFrames())
    return InvalidArgumentError("sim.dataset.first_frame must be in [0, number of frames)");
  return Status::Ok();
}

StatusOr<SimConfig> SimConfigFromJsonText(const std::string& text) {
  json root = json::parse(text, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  if (root.is_discarded()) return InvalidArgumentError("config is not valid JSON");
  if (!root.is_object()) return InvalidArgumentError("config must be a JSON object");
  // "perception" is perception/grid_config.h's section; every other top-level key is a typo.
  for (auto k = root.begin(); k != root.end(); ++k)
    if (k.key() != "sim" && k.key() != "perception") return InvalidArgumentError("unknown config key " + k.key());
  SimConfig c;
  auto it = root.find("sim");
  if (it != root.end()) {
    if (!it->is_object()) return InvalidArgumentError("sim must be an object");
    const json& s = *it;
    for (auto k = s.begin(); k != s.end(); ++k) {
      static const std::set<std::string> kSections = {"city", "traffic", "snippet", "lidar", "sdv", "dataset"};
      if (!kSections.count(k.key())) return InvalidArgumentError("unknown config key sim." + k.key());
    }
    V2V_RETURN_IF_ERROR(ReadSection(s, "sim.", "city", c.city, V2V_VISITOR(VisitCity)));
    V2V_RETURN_IF_ERROR(ReadSection(s, "sim.", "traffic", c.traffic, V2V_VISITOR(VisitTraffic)));
    V2V_RETURN_IF_ERROR(ReadSection(s, "sim.", "snippet", c.snippet, V2V_VISITOR(VisitSnippet)));
    V2V_RETURN_IF_ERROR(ReadSection(s, "sim.", "lidar", c.lidar, V2V_VISITOR(VisitLidar)));
    V2V_RETURN_IF_ERROR(ReadSection(s, "sim.", "sdv", c.sdv, V2V_VISITOR(VisitSdv)));
    auto d = s.find("dataset");
    if (d != s.end()) {
      if (!d->is_object()) return InvalidArgumentError("sim.dataset must be an object");
      for (auto k = d->begin(); k != d->end(); ++k) {
        static const std::set<std::string> kKeys = {"train", "val", "test", "test2", "frame_stride", "first_frame"};
        if (!kKeys.count(k.key())) return InvalidArgumentError("unknown config key sim.dataset." + k.key());
      }
      V2V_RETURN_IF_ERROR(ReadSection(*d, "sim.dataset.", "train", c.dataset.train, V2V_VISITOR(VisitSplit)));
      V2V_RETURN_IF_ERROR(ReadSection(*d, "sim.dataset.", "val", c.dataset.val, V2V_VISITOR(VisitSplit)));
      V2V_RETURN_IF_ERROR(ReadSection(*d, "sim.dataset.", "test", c.dataset.test, V2V_VISITOR(VisitSplit)));
      V2V_RETURN_IF_ERROR(ReadSection(*d, "sim.dataset.", "test2", c.dataset.test2, V2V_VISITOR(VisitSplit)));
      JsonReader r{*d, "sim.dataset.", Status::Ok(), {}};
      r("frame_stride", c.dataset.frame_stride);
      r("first_frame", c.dataset.first_frame);
      V2V_RETURN_IF_ERROR(r.status);
    }
  }
  V2V_RETURN_IF_ERROR(Validate(c));
  return c;
}

StatusOr<SimConfig> LoadSimConfig(const std::string& path) {
  V2V_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  StatusOr<SimConfig> c = SimConfigFromJsonText(text);
  if (!c.ok()) return Status(c.status().code(), path + ": " + c.status().message());
  return c;
}

std::string SimConfigToJsonText(const SimConfig& config) {
  SimConfig c = config;
  json sim;
  auto write = [&](const char* name, auto& opt, auto visit) {
    json o = json::object();
    JsonWriter w{o};
    visit(opt, w);
    sim[name] = o;
  };
  write("city", c.city, V2V_VISITOR(VisitCity));
  write("traffic", c.traffic, V2V_VISITOR(VisitTraffic));
  write("snippet", c.snippet, V2V_VISITOR(VisitSnippet));
  write("lidar", c.lidar, V2V_VISITOR(VisitLidar));
  write("sdv", c.sdv, V2V_VISITOR(VisitSdv));
  json ds = json::object();
  for (auto [name, split] : {std::pair<const char*, SplitRange*>{"train", &c.dataset.train},
                             {"val", &c.dataset.val}, {"test", &c.dataset.test}, {"test2", &c.dataset.test2}}) {
    json o = json::object();
    JsonWriter w{o};
    VisitSplit(*split, w);
    ds[name] = o;
  }
  ds["frame_stride"] = c.dataset.frame_stride;
  ds["first_frame"] = c.dataset.first_frame;
  sim["dataset"] = ds;
  json root;
  root["sim"] = sim;
  return root.dump(2);
}

}  // namespace v2v::sim
