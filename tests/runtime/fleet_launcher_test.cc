// The launcher without DDS or `v2v`: the node command is a shell that writes down the launch it
// was given, so what the launcher settles per node (vendor, epoch with skew, paths) is checked
// directly; a node that dies without a summary is reported, not fatal.
#include "runtime/fleet/fleet_launcher.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;

TEST(FleetLauncherTest, EachNodeIsStartedWithWhatTheLauncherSettledForIt) {
  const fs::path d = fs::temp_directory_path() / ("v2v_launcher_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "writers");
  std::ofstream(d / "writers" / "writers_9.txt") << "an earlier run's\n";
  FleetOptions o;
  o.sdvs = {4, 9, 2};
  o.dds = "mixed";
  o.num_frames = 3;
  o.startup_s = 0.5;
  o.time_scale = 0.5;
  o.out_dir = d.string();
  o.record_dir = (d / "rec").string();
  o.ros2_objects = true;
  o.topic_suffix = "_t";
  o.clock_skew_ms = {{1, 40.0}};
  o.node_command = [](const NodeLaunch& l) {
    std::ostringstream fleet;
    for (uint32_t id : l.fleet) fleet << id << ' ';
    const std::string line = std::to_string(l.index) + " " + l.vendor + " " + std::to_string(l.epoch_unix_ns) + " " + l.metrics_path +
                             " " + l.writer_registry_dir + " " + l.mcap_path + " " + l.ros2_objects_topic + " " + fleet.str();
    return std::vector<std::string>{"/bin/sh", "-c", "echo \"$0\" > \"$1.launch\"", line, l.metrics_path};
  };
  const auto report = RunFleet(o);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_FALSE(report->all_ok) << "no node wrote a summary";
  ASSERT_EQ(report->nodes.size(), 3u);
  EXPECT_FALSE(fs::exists(d / "writers" / "writers_9.txt")) << "an earlier run's writer registry is cleared";
  std::vector<long long> epochs;
  for (size_t i = 0; i < 3; ++i) {
    const uint32_t id = o.sdvs[i];
    const std::string metrics = (d / ("node_" + std::to_string(id) + ".jsonl")).string();
    std::ifstream in(metrics + ".launch");
    size_t index = 99;
    std::string vendor, path, registry, mcap, topic;
    long long epoch = 0;
    ASSERT_TRUE(in >> index >> vendor >> epoch >> path >> registry >> mcap >> topic) << "node " << id << " did not run";
    std::vector<uint32_t> fleet;
    for (uint32_t f; in >> f;) fleet.push_back(f);
    EXPECT_EQ(index, i);
    EXPECT_EQ(vendor, i % 2 ? "fastdds" : "cyclone") << "mixed: alternating";
    EXPECT_EQ(path, metrics);
    EXPECT_EQ(registry, (d / "writers").string());
    EXPECT_EQ(mcap, (d / "rec" / ("vehicle_" + std::to_string(id) + ".mcap")).string());
    EXPECT_EQ(topic, Ros2ObjectsTopic("_t", id));
    EXPECT_EQ(fleet, o.sdvs);
    EXPECT_EQ(report->nodes[i].exit_code, 0);
    epochs.push_back(epoch);
  }
  EXPECT_EQ(epochs[0], epochs[2]);
  EXPECT_EQ(epochs[0] - epochs[1], 80'000'000) << "40 ms ahead at time scale 0.5: the epoch 80 ms earlier";
  const nlohmann::json j = nlohmann::json::parse(report->json, nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["nodes"].size(), 3u);

  FleetOptions none = o;
  none.node_command = nullptr;
  EXPECT_FALSE(RunFleet(none).ok()) << "no command to start nodes with";
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::runtime
