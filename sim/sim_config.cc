#include "sim/sim_config.h"

#include <nlohmann/json.hpp>
#include <algorithm>
#include <sstream>

#include "core/atomic_file.h"
#include "core/setting.h"
#include "core/setting_json.h"

namespace v2v::sim {
namespace {

using nlohmann::json;

// Each section's settings (core/setting.h), declared once: read, validated and written
// from these lists, so a key, its range and its default cannot disagree.
std::vector<Setting> CitySettings(CityOptions& o) {
  return {
      Setting("blocks_x", nullptr, "city blocks along x (roads = blocks + 1)", &o.blocks_x).Range(1, 12),
      Setting("blocks_y", nullptr, "city blocks along y", &o.blocks_y).Range(1, 12),
      Setting("block_size_m", nullptr, "road centreline spacing (m)", &o.block_size_m).Range(60, 400),
      Setting("lanes_per_direction", nullptr, "lanes per direction, right-hand traffic", &o.lanes_per_direction).Range(1, 4),
      Setting("lane_width_m", nullptr, "lane width (m)", &o.lane_width_m).Range(2.5, 5),
      Setting("shoulder_m", nullptr, "parking lane beside the outer lane (m)", &o.shoulder_m).Range(0, 5),
      Setting("corner_radius_m", nullptr, "intersection box = road half width + this (m)", &o.corner_radius_m).Range(1, 15),
      Setting("sidewalk_m", nullptr, "gap between road edge and buildings (m)", &o.sidewalk_m).Range(0.5, 20),
      Setting("building_min_height_m", nullptr, "lowest building (m)", &o.building_min_height_m).Range(2, 200),
      Setting("building_max_height_m", nullptr, "highest building (m)", &o.building_max_height_m).Range(2, 300),
      Setting("empty_lot_probability", nullptr, "lots left open (plazas, car parks)", &o.empty_lot_probability).Range(0, 1),
      Setting("parked_probability", nullptr, "chance a curb slot holds a parked vehicle", &o.parked_probability).Range(0, 1),
  };
}
std::vector<Setting> TrafficSettings(TrafficOptions& o) {
  return {
      Setting("vehicles_per_km_lane", nullptr, "density of moving vehicles", &o.vehicles_per_km_lane).Range(0, 120),
      Setting("speed_min_mps", nullptr, "lowest desired speed drawn per vehicle (m/s)", &o.speed_min_mps).Range(1, 20),
      Setting("speed_max_mps", nullptr, "highest desired speed drawn per vehicle (m/s)", &o.speed_max_mps).Range(1, 20),
      Setting("van_share", nullptr, "share of vans", &o.van_share).Range(0, 1),
      Setting("truck_share", nullptr, "share of trucks and buses", &o.truck_share).Range(0, 1),
      Setting("green_s", nullptr, "signal phase per approach (s)", &o.green_s).Range(2, 60),
      Setting("warmup_s", nullptr, "traffic settles this long before the snippet starts (s)", &o.warmup_s).Range(0, 120),
  };
}
std::vector<Setting> SnippetSettings(SnippetOptions& o) {
  return {
      Setting("duration_s", nullptr, "snippet length (s)", &o.duration_s).Range(1, 120),
      Setting("frame_rate_hz", nullptr, "frames (sweeps) per second", &o.frame_rate_hz).Range(1, 20),
  };
}
std::vector<Setting> LidarSettings(LidarOptions& o) {
  return {
      Setting("beams", nullptr, "laser beams", &o.beams).Range(1, 256),
      Setting("columns", nullptr, "azimuth steps per revolution", &o.columns).Range(16, 8192),
      Setting("fov_up_deg", nullptr, "highest beam's elevation (deg)", &o.fov_up_deg).Range(-45, 45),
      Setting("fov_down_deg", nullptr, "lowest beam's elevation (deg)", &o.fov_down_deg).Range(-89, 45),
      Setting("rotation_hz", nullptr, "revolutions per second", &o.rotation_hz).Range(1, 40),
      Setting("max_range_m", nullptr, "farthest return (m)", &o.max_range_m).Range(10, 500),
      Setting("min_range_m", nullptr, "nearest return (m)", &o.min_range_m).Range(0, 10),
      Setting("mount_above_roof_m", nullptr, "sensor height above the roof (m)", &o.mount_above_roof_m).Range(0, 2),
      Setting("range_noise_m", nullptr, "Gaussian sigma along the ray (m)", &o.range_noise_m).Range(0, 1),
      Setting("dropout", nullptr, "probability a return is lost", &o.dropout).Range(0, 0.99),
      Setting("rolling_shutter", nullptr, "each column sees actors where they are when it fires", &o.rolling_shutter),
  };
}
std::vector<Setting> SdvSettings(SdvOptions& o) {
  return {
      Setting("candidate_radius_m", nullptr, "SDV candidates within this of the recording vehicle (m)", &o.candidate_radius_m)
          .Range(1, 500),
      Setting("max_trigger_offset_s", nullptr, "each SDV's sweep starts at most this after the frame (s)", &o.max_trigger_offset_s)
          .Range(0, 1),
  };
}
std::vector<Setting> SplitSettings(SplitRange& o) {
  return {
      Setting("first_seed", nullptr, "the split's first snippet seed", &o.first_seed),
      Setting("count", nullptr, "snippets in the split", &o.count).Range(0, 1000000),
  };
}
std::vector<Setting> DatasetSettings(DatasetOptions& o) {
  return {
      Setting("frame_stride", nullptr, "frames subsampled from each snippet (10: one sample per second)", &o.frame_stride),
      Setting("first_frame", nullptr, "first sampled frame (leaves room for the past sweeps)", &o.first_frame),
  };
}

// The config's sections as (path, settings), in file order; the dataset's splits nested.
std::vector<std::pair<std::string, std::vector<Setting>>> Sections(SimConfig& c) {
  return {{"sim.city", CitySettings(c.city)},
          {"sim.traffic", TrafficSettings(c.traffic)},
          {"sim.snippet", SnippetSettings(c.snippet)},
          {"sim.lidar", LidarSettings(c.lidar)},
          {"sim.sdv", SdvSettings(c.sdv)},
          {"sim.dataset", DatasetSettings(c.dataset)},
          {"sim.dataset.train", SplitSettings(c.dataset.train)},
          {"sim.dataset.val", SplitSettings(c.dataset.val)},
          {"sim.dataset.test", SplitSettings(c.dataset.test)},
          {"sim.dataset.test2", SplitSettings(c.dataset.test2)}};
}

// The sections directly under `path` ("sim" -> city, ..., dataset), by their last name.
std::vector<std::string> ChildrenOf(const std::vector<std::pair<std::string, std::vector<Setting>>>& sections,
                                    const std::string& path) {
  std::vector<std::string> names;
  for (const auto& [p, settings] : sections)
    if (p.rfind(path + ".", 0) == 0 && p.find('.', path.size() + 1) == std::string::npos) names.push_back(p.substr(path.size() + 1));
  return names;
}

// "sim.dataset.train" -> {"sim", "dataset", "train"}: the objects a section's path walks through.
std::vector<std::string> PathNames(const std::string& path) {
  std::vector<std::string> names;
  for (size_t a = 0; a <= path.size();) {
    const size_t b = std::min(path.find('.', a), path.size());
    names.push_back(path.substr(a, b - a));
    a = b + 1;
  }
  return names;
}

const json* Child(const json& parent, const std::string& path) {
  const json* j = &parent;
  for (const std::string& name : PathNames(path)) {
    auto it = j->find(name);
    if (it == j->end()) return nullptr;
    j = &*it;
  }
  return j;
}

}  // namespace

Status Validate(const SimConfig& config) {
  SimConfig c = config;  // the settings bind mutable fields
  for (const auto& [path, settings] : Sections(c)) {
    const std::string e = FirstSettingError(settings, path + ".");
    if (!e.empty()) return InvalidArgumentError(e);
  }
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
    if (k.key() != "sim" && k.key() != "perception") return InvalidArgumentError("config: unknown key " + k.key());
  SimConfig c;
  auto sections = Sections(c);
  if (const json* sim = Child(root, "sim")) V2V_RETURN_IF_ERROR(ReadSettings(*sim, "config", "sim.", {}, ChildrenOf(sections, "sim")));
  for (const auto& [path, settings] : sections)
    if (const json* j = Child(root, path)) V2V_RETURN_IF_ERROR(ReadSettings(*j, "config", path + ".", settings, ChildrenOf(sections, path)));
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
  nlohmann::ordered_json root = nlohmann::ordered_json::object();
  for (const auto& [path, settings] : Sections(c)) {
    nlohmann::ordered_json* j = &root;
    for (const std::string& name : PathNames(path)) j = &(*j)[name];  // the section's object, made on the way
    const nlohmann::ordered_json values = SettingsToJson(settings);
    for (auto it = values.begin(); it != values.end(); ++it) (*j)[it.key()] = it.value();
  }
  return root.dump(2);
}

}  // namespace v2v::sim
