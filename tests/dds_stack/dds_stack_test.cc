// Integration into DDS stacks: programs written against idl/v2v_messages.idl only (one per
// vendor, tests/dds_stack/idl_listener_*.c*) read the DetectionFrames of a running fleet of
// real vehicles, using only the published XML configs (deploy/dds/).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <regex>
#include <string>
#include <tuple>
#include <thread>
#include <vector>

#include "tests/cli_run.h"
#include "tests/dds_stack/stack_programs.h"

namespace {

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

// What a node fused per sweep (its metrics lines): sweep start - offset -> "senders|delays".
std::map<long long, std::string> FusedInputs(const std::filesystem::path& metrics, long long offset) {
  std::map<long long, std::string> fused;
  std::ifstream in(metrics);
  std::string line;
  std::smatch d, s, t;
  while (std::getline(in, line))
    if (line.find("\"sweep\"") != std::string::npos && std::regex_search(line, d, std::regex(R"("delta_t_ms":\[([^\]]*)\])")) &&
        std::regex_search(line, s, std::regex(R"("senders":\[([^\]]*)\])")) && std::regex_search(line, t, std::regex(R"("t_ns":(\d+))")))
      fused[std::stoll(t[1]) - offset] = s[1].str() + "|" + d[1].str();
  return fused;
}

struct HeardObject {
  double x, y, yaw, length, width, p, end_x, end_y;
};

// PRINT_OBJECTS lines of the ROS 2 listener: (vehicle id, stamp - offset) -> its objects, by x.
std::map<std::pair<std::string, long long>, std::vector<HeardObject>> ObjectsHeard(const std::string& output, long long offset) {
  std::map<std::pair<std::string, long long>, std::vector<HeardObject>> by_sweep;
  std::istringstream lines(output);
  std::string line;
  std::smatch m;
  const std::regex sample(R"(sample rt/v2v\w+/vehicle_(\d+)/perception/object_recognition/objects (-?\d+) \d+ 1)");
  const std::regex object(R"(object rt/v2v\w+/vehicle_(\d+)/perception/object_recognition/objects (-?\d+) (.*))");
  while (std::getline(lines, line)) {
    if (std::regex_match(line, m, sample)) by_sweep[{m[1], std::stoll(m[2]) - offset}];  // a sweep with no objects counts
    if (!std::regex_match(line, m, object)) continue;
    HeardObject o{};
    std::istringstream f(m[3].str());
    f >> o.x >> o.y >> o.yaw >> o.length >> o.width >> o.p >> o.end_x >> o.end_y;
    by_sweep[{m[1], std::stoll(m[2]) - offset}].push_back(o);
  }
  for (auto& [key, objects] : by_sweep)
    std::sort(objects.begin(), objects.end(), [](const HeardObject& a, const HeardObject& b) { return std::tie(a.x, a.y) < std::tie(b.x, b.y); });
  return by_sweep;
}

// A vehicle stack's sensors feed the nodes: a program built from idl/ros2/ alone plays V2V-Sim
// sweeps (recorded with `v2v sim record-sweeps`, 4 earlier ones as history) as PointCloud2 +
// Odometry, the way a LiDAR driver and a localiser would (one Cyclone program, one Fast DDS
// program), with some faulty samples among them;
// two nodes sensing over DDS (one per vendor) exchange V2VNet messages, refuse the faulty input
// with counted reasons, and the PredictedObjects they publish equal those of sim-fed nodes (the
// launcher's) for the same sweeps.
TEST(DdsStackTest, NodesSensingOverDdsPublishWhatSimFedNodesPublishForTheSameSweeps) {
  namespace fs = std::filesystem;
  const std::string suffix = "_sen" + std::to_string(::getpid());
  const fs::path out = "/tmp/v2v_dds_sensor" + suffix;
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string dds = std::string(V2V_SOURCE_DIR) + "/deploy/dds/";
  const std::string listener = "PRINT_OBJECTS=1 CYCLONEDDS_URI=file://" + dds + "cyclonedds.xml " ROS2_CYCLONE_LISTENER " ";
  // The live nodes run on the wall clock, two V2VNet nodes on a 2-core host that may be busy
  // with other tests: a 5 Hz LiDAR (the scenario's frame rate, in a config) and the longest
  // window (1 s) keep every message in before its deadline, so the fused inputs are the same in
  // both runs. An ideal link: nothing lost on purpose.
  const fs::path config = out / "lidar_5hz.json";
  std::ofstream(config) << R"({"sim": {"snippet": {"frame_rate_hz": 5}}})";
  const std::string global = "--config " + config.string() + " ";
  const std::string common = "--method v2vnet+codec --link ideal --window-ms 1000 ";
  auto topic = [](const std::string& sfx, const std::string& id, const std::string& what) {
    return "/v2v" + sfx + "/vehicle_" + id + "/" + what;
  };
  const std::string objects = "perception/object_recognition/objects";

  // Sim-fed: frames 4..9 of the default scenario.
  v2v::testing_support::CliRun fleet_run;
  std::thread fleet([&] {
    fleet_run = v2v::testing_support::V2v(global + "fleet --ros2-objects --sdvs 2 --first-frame 4 --frames 6 --time-scale 0.5 --startup 15 "
                                          "--no-score " + common + "--out " + (out / "fleet").string() + " --topic-suffix " + suffix + "s");
  });
  const std::vector<std::string> ids = FleetIds(out / "fleet", 2);
  if (ids.size() != 2u) {
    fleet.join();
    FAIL() << "the fleet started no 2 vehicles:\n" << fleet_run.output;
  }
  Heard sim_heard;
  std::thread l1([&] { sim_heard = Listen("EXPECT_SAMPLES=12 IDLE_EXIT_S=8 " + listener + "60 rt" + topic(suffix + "s", ids[0], objects) + " rt" + topic(suffix + "s", ids[1], objects)); });
  fleet.join();
  l1.join();
  ASSERT_EQ(fleet_run.code, 0) << fleet_run.output;

  // The same vehicles' sweeps 0..9 as recordings; their footprints for the DDS-fed nodes.
  std::map<std::string, std::string> footprint;
  for (const std::string& id : ids) {
    const auto rec = v2v::testing_support::V2v(global + "sim record-sweeps --id " + id + " --first-frame 4 --frames 6 --past 4 --out " +
                                               (out / ("rec_" + id)).string());
    ASSERT_EQ(rec.code, 0) << rec.output;
    std::ifstream index(out / ("rec_" + id) / "sweeps.txt");
    std::string key, l, w;
    while (index >> key)
      if (key == "footprint" && index >> l >> w) footprint[id] = l + "x" + w;
    ASSERT_TRUE(footprint.count(id)) << "no footprint in the recording of vehicle " << id;
  }

  // DDS-fed: each node senses its own topics; 10 sweeps (the 4 history ones included), then ends.
  const std::string sfx = suffix + "d";
  Heard dds_heard, player;  // player: the Cyclone one
  std::vector<Heard> node_runs(2);
  std::vector<std::thread> threads;
  threads.emplace_back([&] { dds_heard = Listen("EXPECT_SAMPLES=20 IDLE_EXIT_S=8 " + listener + "60 rt" + topic(sfx, ids[0], objects) + " rt" + topic(sfx, ids[1], objects)); });
  for (size_t i = 0; i < 2; ++i) {
    threads.emplace_back([&, i] {
      const std::string& id = ids[i];
      // Bounded: a node that misses a sweep (best effort) would wait for it until SIGTERM.
      node_runs[i] = Listen(
          "(timeout -s TERM 90 " V2V_BINARY " " + global + "node --sensor dds --sensor-period-ms 200 --dds " + std::string(i == 0 ? "fastdds" : "cyclone") + " --id " + id + " --fleet " + ids[0] + "," +
          ids[1] + " --frames 10 " + common + "--footprint " + footprint[id] + " --topic-suffix " + sfx +
          " --cloud-topic " + topic(sfx, id, "sensing/lidar/concatenated/pointcloud") + " --odometry-topic " +
          topic(sfx, id, "localization/kinematic_state") + " --ros2-objects " + topic(sfx, id, objects) + " --metrics " +
          (out / ("dds_" + id + ".jsonl")).string() + " --record-sweeps " + (out / ("live_" + id)).string() + ") 2>&1; echo exit $?");
    });
  }
  // One player per vendor, each feeding the node of the other vendor (a Cyclone driver for the
  // Fast DDS node, a Fast DDS one for the Cyclone node), sharing one stamp offset via SYNC_DIR.
  fs::create_directories(out / "sync");
  const std::string sync = "BAD_INPUT=1 SYNC_PLAYERS=2 SYNC_DIR=" + (out / "sync").string() + " ";
  auto plays = [&](size_t i) { return " " + (out / ("rec_" + ids[i])).string() + " /v2v" + sfx + "/vehicle_" + ids[i]; };
  Heard fastdds_player;
  threads.emplace_back([&] { player = Listen(sync + "CYCLONEDDS_URI=file://" + dds + "cyclonedds.xml " ROS2_CYCLONE_PLAYER " 60" + plays(0)); });
  threads.emplace_back([&] { fastdds_player = Listen(sync + ROS2_FASTDDS_PLAYER " " + dds + "fastdds.xml 60" + plays(1)); });
  for (std::thread& t : threads) t.join();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(player.output, m, std::regex(R"(offset_ns (-?\d+))"))) << player.output;
  const long long offset = std::stoll(m[1]);
  EXPECT_NE(fastdds_player.output.find("offset_ns " + std::to_string(offset)), std::string::npos) << fastdds_player.output;
  for (const Heard* p : {&player, &fastdds_player})
    EXPECT_NE(p->output.find("player: 10 clouds, 10 poses, 5 bad samples"), std::string::npos) << p->output;
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_NE(node_runs[i].output.find("exit 0"), std::string::npos) << node_runs[i].output;
    EXPECT_NE(node_runs[i].output.find("\"sweeps\":10"), std::string::npos) << node_runs[i].output;
    // Each refused with its reason; nothing else changes (the objects below).
    EXPECT_NE(node_runs[i].output.find("\"sensor_rejected\":{\"bad_fields\":1,\"non_finite_pose\":1,\"out_of_order\":2,"
                                       "\"too_many_points\":1}"), std::string::npos) << node_runs[i].output;
  }

  // What each DDS-fed node sensed, recorded (--record): the player's sweeps, stamps moved by the
  // offset, the same points byte for byte; and a node replays it (--sensor recording) to the same
  // detections wherever the live run fused nothing but its own.
  for (const std::string& id : ids) {
    auto lines = [](const fs::path& index) {
      std::vector<std::vector<std::string>> sweeps;
      std::ifstream in(index);
      std::string line;
      while (std::getline(in, line)) {
        std::istringstream f(line);
        std::vector<std::string> fields;
        for (std::string w; f >> w;) fields.push_back(w);
        if (!fields.empty() && fields[0] == "sweep") sweeps.push_back(fields);
      }
      return sweeps;
    };
    const auto played = lines(out / ("rec_" + id) / "sweeps.txt");
    const auto sensed = lines(out / ("live_" + id) / "sweeps.txt");
    ASSERT_EQ(sensed.size(), played.size()) << "vehicle " << id;
    for (size_t k = 0; k < played.size(); ++k) {
      EXPECT_EQ(sensed[k][1], played[k][1]) << "frame";
      EXPECT_EQ(std::stoll(sensed[k][2]), std::stoll(played[k][2]) + offset) << "stamp";
      EXPECT_EQ(sensed[k][3], played[k][3]) << "x";
      EXPECT_EQ(sensed[k][4], played[k][4]) << "y";
      EXPECT_NEAR(std::stod(sensed[k][5]), std::stod(played[k][5]), 1e-12) << "heading, through a quaternion";
      auto data = [](const fs::path& pcd) {
        std::ifstream in(pcd, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const size_t at = bytes.find("DATA binary\n");
        return at == std::string::npos ? std::string() : bytes.substr(at);
      };
      const std::string a = data(out / ("live_" + id) / sensed[k][6]), b = data(out / ("rec_" + id) / played[k][6]);
      EXPECT_FALSE(a.empty());
      EXPECT_TRUE(a == b) << "vehicle " << id << ": the points of " << sensed[k][6] << " differ from what was played";
    }
    const auto replay = v2v::testing_support::V2v(global + "node --sensor recording --recording " + (out / ("live_" + id)).string() +
                                                  " --id " + id + " --fleet " + ids[0] + "," + ids[1] + " " + common +
                                                  "--topic-suffix " + suffix + "r --metrics " + (out / ("replay_" + id + ".jsonl")).string());
    ASSERT_EQ(replay.code, 0) << replay.output;
    EXPECT_NE(replay.output.find("\"sweeps\":10"), std::string::npos) << replay.output;
    auto detections = [](const fs::path& metrics) {
      std::map<int, std::pair<std::string, std::string>> by_frame;  // frame -> (senders, detections)
      std::ifstream in(metrics);
      std::string line;
      std::smatch d, f, s;
      while (std::getline(in, line))
        if (std::regex_search(line, d, std::regex(R"("detections":(\d+))")) && std::regex_search(line, f, std::regex(R"("frame":(\d+))")) &&
            std::regex_search(line, s, std::regex(R"("senders":\[([^\]]*)\])")))
          by_frame[std::stoi(f[1])] = {s[1], d[1]};
      return by_frame;
    };
    const auto live_dets = detections(out / ("dds_" + id + ".jsonl"));
    const auto replay_dets = detections(out / ("replay_" + id + ".jsonl"));
    for (const auto& [frame, got] : live_dets) {
      if (got.first.empty() && replay_dets.count(frame)) {
        EXPECT_EQ(replay_dets.at(frame).second, got.second) << "vehicle " << id << ", frame " << frame;
      }
    }
  }

  const auto reference = ObjectsHeard(sim_heard.output, 0);
  const auto live = ObjectsHeard(dds_heard.output, offset);
  ASSERT_EQ(reference.size(), 12u) << "2 vehicles x 6 sweeps, reliable:\n" << sim_heard.output;
  // A real-time node fuses what has arrived by its deadline: a sender's first sweeps (a cold
  // network is slow) can miss it in either run. Outputs are compared where both runs fused the
  // same senders' frames with the same delays. How many sweeps that is depends on the host's
  // speed (an idle fast host: 10 to 12 of 12; CI's loaded one: 7; a host 2x slower: 5), which is
  // the benchmarks' to measure, not this test's; it needs enough of them fusing the other
  // vehicle's message for the comparison to mean something.
  int compared_sweeps = 0, compared_fused = 0, compared_objects = 0;
  double max_diff = 0;
  for (const auto& [key, want] : reference) {
    const auto sim_in = FusedInputs(out / "fleet" / ("node_" + key.first + ".jsonl"), 0);
    const auto dds_in = FusedInputs(out / ("dds_" + key.first + ".jsonl"), offset);
    ASSERT_TRUE(sim_in.count(key.second) && dds_in.count(key.second)) << "vehicle " << key.first << ", sweep at " << key.second;
    if (sim_in.at(key.second) != dds_in.at(key.second)) continue;
    const auto it = live.find(key);
    ASSERT_NE(it, live.end()) << "vehicle " << key.first << " sensing over DDS published nothing for the sweep at " << key.second;
    const std::vector<HeardObject>& got = it->second;
    ASSERT_EQ(got.size(), want.size()) << "vehicle " << key.first << ", sweep at " << key.second;
    for (size_t k = 0; k < want.size(); ++k) {
      // Equal up to the pose's trip through a quaternion (a last-bit heading difference).
      EXPECT_NEAR(got[k].x, want[k].x, 1e-3);
      EXPECT_NEAR(got[k].y, want[k].y, 1e-3);
      EXPECT_NEAR(got[k].yaw, want[k].yaw, 1e-3);
      EXPECT_NEAR(got[k].length, want[k].length, 1e-3);
      EXPECT_NEAR(got[k].width, want[k].width, 1e-3);
      EXPECT_NEAR(got[k].p, want[k].p, 1e-3);
      EXPECT_NEAR(got[k].end_x, want[k].end_x, 1e-3);
      EXPECT_NEAR(got[k].end_y, want[k].end_y, 1e-3);
      for (double diff : {got[k].x - want[k].x, got[k].y - want[k].y, got[k].yaw - want[k].yaw, got[k].p - want[k].p,
                          got[k].end_x - want[k].end_x, got[k].end_y - want[k].end_y})
        max_diff = std::max(max_diff, std::abs(diff));
      ++compared_objects;
    }
    ++compared_sweeps;
    compared_fused += sim_in.at(key.second) != "|";
  }
  EXPECT_GE(compared_fused, 4) << "sweeps fusing the other vehicle's V2VNet message, compared (of 12 sweeps; " << compared_sweeps
                                << " with the same inputs fused in both runs)";
  EXPECT_GT(compared_objects, 10 * compared_sweeps) << "many cars per sweep";
  std::printf("compared %d of 12 sweeps (%d fusing the other's message), %d objects, largest difference %.2g\n",
              compared_sweeps, compared_fused, compared_objects, max_diff);
  fs::remove_all(out);
}

}  // namespace
