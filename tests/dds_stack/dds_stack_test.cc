// Integration into DDS stacks: programs written against idl/v2v_messages.idl only (one per
// vendor, tests/dds_stack/idl_listener_*.c*) read the DetectionFrames of a running fleet of
// real vehicles, using only the published XML configs (deploy/dds/).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli_run.h"

namespace {

struct Heard {
  long frames = -1;
  int vehicles = -1;
  long detections = -1;
  std::string output;
};

Heard Listen(const std::string& command) {
  Heard h;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) h.output.append(buf, n);
  pclose(p);
  std::smatch m;
  if (std::regex_search(h.output, m, std::regex(R"((\d+) frames from (\d+) vehicles, (\d+) detections)"))) {
    h.frames = std::stol(m[1]);
    h.vehicles = std::stoi(m[2]);
    h.detections = std::stol(m[3]);
  }
  return h;
}

TEST(DdsStackTest, IdlOnlyProgramsOfBothVendorsReadAFleetsDetections) {
  const std::string suffix = "_idl" + std::to_string(::getpid());
  const std::string topic = "v2v_detections" + suffix;
  const std::string dds = std::string(V2V_SOURCE_DIR) + "/deploy/dds/";
  const std::string seconds = "30";
  Heard cyclone, fastdds;
  std::thread c([&] { cyclone = Listen("CYCLONEDDS_URI=file://" + dds + "cyclonedds.xml " CYCLONE_LISTENER " " + topic + " " + seconds); });
  std::thread f([&] { fastdds = Listen(std::string(FASTDDS_LISTENER) + " " + topic + " " + seconds + " " + dds + "fastdds.xml"); });
  const std::string models = std::string(V2V_SOURCE_DIR) + "/deploy/models/";
  // Vendors alternate per node; No Fusion keeps the fleet cheap (real detections all the same).
  const auto run = v2v::testing_support::V2v(
      "fleet --method nofusion --dds mixed --sdvs 3 --frames 20 --time-scale 0.5 --startup 12 --backbone " + models +
      "pretrain/model.pt --out /tmp/v2v_idl_fleet" + suffix + " --topic-suffix " + suffix);
  c.join();
  f.join();
  ASSERT_EQ(run.code, 0) << run.output;
  for (const Heard* h : {&cyclone, &fastdds}) {
    EXPECT_EQ(h->vehicles, 3) << h->output;
    EXPECT_GE(h->frames, 50) << "3 vehicles x 20 sweeps, best effort on loopback: " << h->output;
    EXPECT_GT(h->detections, h->frames) << "several boxes per frame: " << h->output;
  }
}

// A ROS 2 stack's view: programs built from idl/ros2/ alone (ROS 2's DDS type names, rt/
// topics, Autoware's QoS) read each vehicle's fused objects as Autoware PredictedObjects; every
// sample is well formed and holds exactly the detections the vehicle published for that sweep.
TEST(DdsStackTest, Ros2ProgramsOfBothVendorsReadEachVehiclesObjectsAsItsDetections) {
  namespace fs = std::filesystem;
  const std::string suffix = "_ros" + std::to_string(::getpid());
  const fs::path out = "/tmp/v2v_ros2_fleet" + suffix;
  fs::remove_all(out);
  const std::string models = std::string(V2V_SOURCE_DIR) + "/deploy/models/";
  v2v::testing_support::CliRun run;
  std::thread fleet([&] {
    run = v2v::testing_support::V2v("fleet --ros2-objects --method nofusion --dds mixed --sdvs 3 --frames 20 --time-scale 0.5 "
                                    "--startup 12 --backbone " + models + "pretrain/model.pt --out " + out.string() +
                                    " --topic-suffix " + suffix);
  });
  // The launcher names each node's log as it spawns it: the vehicles' ids, before they sense.
  std::vector<std::string> ids;
  for (int i = 0; i < 200 && ids.size() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ids.clear();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("node_", 0) == 0 && e.path().extension() == ".log") ids.push_back(n.substr(5, n.size() - 9));
    }
  }
  std::string topics;
  for (const std::string& id : ids) topics += " rt/v2v" + suffix + "/vehicle_" + id + "/perception/object_recognition/objects";
  const std::string dds = std::string(V2V_SOURCE_DIR) + "/deploy/dds/";
  Heard cyclone, fastdds;
  std::thread c([&] { cyclone = Listen("CYCLONEDDS_URI=file://" + dds + "cyclonedds.xml " ROS2_CYCLONE_LISTENER " 30" + topics); });
  std::thread f([&] { fastdds = Listen(std::string(ROS2_FASTDDS_LISTENER) + " " + dds + "fastdds.xml 30" + topics); });
  fleet.join();
  c.join();
  f.join();
  ASSERT_EQ(ids.size(), 3u);
  ASSERT_EQ(run.code, 0) << run.output;
  // What each vehicle published per sweep (its metrics lines: sweep start, detections).
  std::map<std::pair<std::string, long long>, long> published;
  for (const std::string& id : ids) {
    std::ifstream in(out / ("node_" + id + ".jsonl"));
    std::string line;
    std::smatch t, d;
    while (std::getline(in, line))
      if (line.find("\"sweep\"") != std::string::npos && std::regex_search(line, t, std::regex(R"("t_ns":(-?\d+))")) &&
          std::regex_search(line, d, std::regex(R"("detections":(\d+))")))
        published[{id, std::stoll(t[1])}] = std::stol(d[1]);
  }
  ASSERT_EQ(published.size(), 60u) << "3 vehicles x 20 sweeps";
  for (const Heard* h : {&cyclone, &fastdds}) {
    std::map<std::string, int> heard;
    std::istringstream lines(h->output);
    std::string line;
    std::smatch m;
    while (std::getline(lines, line)) {
      if (!std::regex_match(line, m, std::regex(R"(sample rt/v2v\w+/vehicle_(\d+)/perception/object_recognition/objects (-?\d+) (\d+) (\d))"))) continue;
      const std::string id = m[1];
      ++heard[id];
      EXPECT_EQ(m[4], "1") << "malformed PredictedObjects: " << line;
      const auto it = published.find({id, std::stoll(m[2])});
      ASSERT_NE(it, published.end()) << "a stamp no sweep of vehicle " << id << " had: " << line;
      EXPECT_EQ(std::stol(m[3]), it->second) << line;
    }
    for (const std::string& id : ids)
      EXPECT_GE(heard[id], 18) << "reliable, subscribed before the first sweep: vehicle " << id << "\n" << h->output;
  }
  fs::remove_all(out);
}

// A secure fleet: the same IDL-only Cyclone program joins with nothing but the XML config the
// PKI script writes for the observer (Cyclone's <Security> section); without it, it hears nothing.
TEST(DdsStackTest, SecureFleetIsReadableWithTheObserversXmlSecuritySectionOnly) {
  const std::string suffix = "_sidl" + std::to_string(::getpid());
  const std::string topic = "v2v_detections" + suffix;
  const std::string pki = "/tmp/v2v_sidl_pki" + suffix;
  // CA, governance and observer now; `v2v fleet --secure` adds its vehicles to the same CA.
  ASSERT_EQ(std::system((std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh " + pki + " 0 >/dev/null").c_str()), 0);
  const std::string plain_xml = std::string(V2V_SOURCE_DIR) + "/deploy/dds/cyclonedds.xml";
  Heard secure, plain;
  std::thread s([&] { secure = Listen("CYCLONEDDS_URI=file://" + pki + "/cyclonedds_observer.xml " CYCLONE_LISTENER " " + topic + " 20 'sdv_*'"); });
  std::thread p([&] { plain = Listen("CYCLONEDDS_URI=file://" + plain_xml + " " CYCLONE_LISTENER " " + topic + " 20 'sdv_*'"); });
  const auto run = v2v::testing_support::V2v("fleet --method synthetic --sdvs 3 --frames 30 --startup 5 --secure " + pki +
                                             " --out /tmp/v2v_sidl_fleet" + suffix + " --topic-suffix " + suffix);
  s.join();
  p.join();
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_EQ(secure.vehicles, 3) << secure.output;
  EXPECT_GE(secure.frames, 60) << "3 vehicles x 30 sweeps: " << secure.output;
  EXPECT_EQ(plain.frames, 0) << "a participant without credentials read a secure fleet: " << plain.output;
  std::system(("rm -rf " + pki + " /tmp/v2v_sidl_fleet" + suffix).c_str());
}

}  // namespace
