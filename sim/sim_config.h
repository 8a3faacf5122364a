// SimConfig: every knob of V2V-Sim, with its defaults in one place.
//
// Loaded from the "sim" section of an experiment config (deploy/configs/*.json). Loading
// is strict: unknown keys, wrong types and out-of-range values are kInvalidArgument with
// the dotted key path in the message ("sim.lidar.beams must be in [1, 256], got 0"), so a
// typo in a config never silently falls back to a default.
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"

namespace v2v::sim {

struct CityOptions {
  int blocks_x = 4;                // city blocks along x (roads = blocks + 1)
  int blocks_y = 3;                // city blocks along y
  double block_size_m = 110.0;     // road centreline spacing
  int lanes_per_direction = 2;     // multi-lane roads, right-hand traffic
  double lane_width_m = 3.5;
  double shoulder_m = 2.5;         // parking lane beside the outer lane
  double corner_radius_m = 4.0;    // intersection box = road half width + this
  double sidewalk_m = 3.0;         // gap between road edge and buildings
  double building_min_height_m = 5.0;
  double building_max_height_m = 30.0;
  double empty_lot_probability = 0.2;  // lots left open (plazas, car parks)
  double parked_probability = 0.35;    // chance a curb slot holds a parked vehicle
};

struct TrafficOptions {
  double vehicles_per_km_lane = 11.0;  // density of moving vehicles (=> ~10 SDV candidates, as the paper)
  double speed_min_mps = 8.0;          // desired speeds drawn per vehicle
  double speed_max_mps = 20.0;
  double van_share = 0.2;
  double truck_share = 0.1;            // trucks and buses
  double green_s = 8.0;                // signal phase per approach
  double warmup_s = 12.0;              // traffic settles before the snippet starts
};

struct SnippetOptions {
  double duration_s = 25.0;  // frames at 10 Hz: 250
  int frame_rate_hz = 10;
};

struct LidarOptions {
  int beams = 64;
  int columns = 2048;          // azimuth steps per revolution
  double fov_up_deg = 3.0;
  double fov_down_deg = -25.0;
  double rotation_hz = 10.0;   // one sweep per frame
  double max_range_m = 120.0;
  double min_range_m = 1.0;
  double mount_above_roof_m = 0.3;
  double range_noise_m = 0.02;  // Gaussian sigma along the ray
  double dropout = 0.03;        // probability a return is lost
  bool rolling_shutter = true;  // each column sees actors where they are when it fires
};

struct SdvOptions {
  double candidate_radius_m = 70.0;  // paper: candidates within 70 m of the recording vehicle
  double max_trigger_offset_s = 0.1; // each SDV's sweep starts this much after the frame, at most
};

struct SplitRange {
  uint64_t first_seed = 0;
  int count = 0;
};

struct DatasetOptions {
  SplitRange train{100000, 300};
  SplitRange val{200000, 20};
  SplitRange test{300000, 50};   // the development split: scored between training runs
  SplitRange test2{400000, 50};  // held out: scored once per frozen recipe (README says when)
  int frame_stride = 10;   // frames subsampled from each snippet (10 => one sample per second)
  int first_frame = 5;     // leaves the past 5 sweeps inside the snippet
};

struct SimConfig {
  CityOptions city;
  TrafficOptions traffic;
  SnippetOptions snippet;
  LidarOptions lidar;
  SdvOptions sdv;
  DatasetOptions dataset;

  int NumFrames() const { return static_cast<int>(snippet.duration_s * snippet.frame_rate_hz + 0.5); }
  double FramePeriodS() const { return 1.0 / snippet.frame_rate_hz; }
  // The sweep period every consumer of a scenario uses (nodes, fleet, evaluation).
  int64_t FramePeriodNs() const { return 1'000'000'000LL / snippet.frame_rate_hz; }
};

// Checks every range; returns the first violation.
Status Validate(const SimConfig& config);

// Parses the "sim" object of a config file's JSON text (the whole file; other top-level
// sections are ignored here and belong to other modules). A file without "sim" gives the
// defaults. Validates the result.
StatusOr<SimConfig> SimConfigFromJsonText(const std::string& json_text);
// Reads and parses a config file.
StatusOr<SimConfig> LoadSimConfig(const std::string& path);
// The full "sim" section with every value, for manifests and --print-config.
std::string SimConfigToJsonText(const SimConfig& config);

}  // namespace v2v::sim
