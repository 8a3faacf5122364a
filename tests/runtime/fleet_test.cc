// Multi-process integration: real `v2v node` processes over loopback DDS.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/crc32c.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/transport.h"
#include "tests/runtime/process_test_util.h"

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;

using test_util::LastJsonLine;
using test_util::ReadJson;
using test_util::Shell;
using test_util::TempDir;

TEST(FleetTest, FourNodesExchangeAndFuseFramesWithBothVendors) {
  const fs::path d = TempDir("fleet4");
  const std::string suffix = "_t" + std::to_string(::getpid());
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 4 --frames 20 --startup 3 --dds mixed --out " +
                       d.string() + " --topic-suffix " + suffix + " > " + (d / "out.txt").string() + " 2>&1");
  ASSERT_EQ(rc, 0) << std::ifstream(d / "out.txt").rdbuf();
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["totals"]["all_ok"].get<bool>());
  EXPECT_EQ(r["nodes"].size(), 4u);
  // The timings name the CPU they ran on.
  ASSERT_TRUE(r.contains("host") && r["host"].is_object()) << r.dump();
  EXPECT_FALSE(r["host"]["cpu"].get<std::string>().empty());
  EXPECT_GT(r["host"]["logical_cpus"].get<int>(), 0);
  EXPECT_EQ(r["totals"]["sweeps"].get<int>(), 80);
  EXPECT_GT(r["totals"]["fused_per_sweep"].get<double>(), 0.5);
  EXPECT_TRUE(r["totals"]["rejected"].empty());
  // Every sample each node received is accounted for, and own samples are not "received".
  EXPECT_TRUE(r["totals"]["accounting_balanced"].get<bool>()) << r["totals"]["accounting"].dump();
  EXPECT_GT(r["totals"]["accounting"]["fused"].get<uint64_t>(), 0u);
  for (const auto& n : r["nodes"]) {
    EXPECT_EQ(n["summary"]["sent_frames"].get<int>(), 20);
    for (double dt : n["summary"]["delta_t_ms"]) {
      EXPECT_GE(dt, 0.0);
      EXPECT_LE(dt, 300.0);
    }
  }
  fs::remove_all(d);
}

TEST(FleetTest, KilledNodeIsReportedAndTheOthersKeepRunning) {
  const fs::path d = TempDir("fleetkill");
  const std::string suffix = "_k" + std::to_string(::getpid());
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 30 --startup 3 --kill 1:4.0 --out " +
                       d.string() + " --topic-suffix " + suffix + " > " + (d / "out.txt").string() + " 2>&1");
  EXPECT_EQ(rc, 1) << "the launcher reports the failure";
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  const auto& nodes = r["nodes"];
  ASSERT_EQ(nodes.size(), 3u);
  EXPECT_EQ(nodes[1]["signal"].get<int>(), SIGKILL);
  EXPECT_TRUE(nodes[1]["killed_by_launcher"].get<bool>());
  for (size_t i : {0u, 2u}) {
    EXPECT_TRUE(nodes[i]["ok"].get<bool>());
    EXPECT_EQ(nodes[i]["summary"]["sweeps"].get<int>(), 30);
  }
  std::ifstream out_file(d / "out.txt");
  const std::string out((std::istreambuf_iterator<char>(out_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(out.find("killed by launcher"), std::string::npos) << out;
  fs::remove_all(d);
}

// A vehicle stopped (SIGSTOP) for 1.5 s and resumed: it runs behind and counts its deadline
// misses; what it sends late is aged out by the others (too old at validation, or stale in
// the window), never fused; every vehicle still finishes every sweep.
TEST(FleetTest, StalledNodeIsAgedOutNotFused) {
  const fs::path d = TempDir("fleetstall");
  const std::string suffix = "_s" + std::to_string(::getpid());
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 60 --startup 3 --link ideal "
                       "--stall 1:4.5:1.5 --out " + d.string() + " --topic-suffix " + suffix + " > " + (d / "out.txt").string() + " 2>&1");
  ASSERT_EQ(rc, 0) << std::ifstream(d / "out.txt").rdbuf();
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  const auto& nodes = r["nodes"];
  ASSERT_EQ(nodes.size(), 3u);
  EXPECT_TRUE(nodes[1]["stalled_by_launcher"].get<bool>());
  EXPECT_GT(nodes[1]["summary"]["deadline_misses"].get<int>(), 5) << "1.5 s behind at 10 Hz";
  int aged_out = 0;
  for (size_t i : {0u, 2u}) {
    const auto& s = nodes[i]["summary"];
    EXPECT_EQ(s["sweeps"].get<int>(), 60);
    aged_out += s["window"]["stale"].get<int>() + s["rejected"].value("too_old", 0) + s["window"]["late"].get<int>();
    for (double dt : s["delta_t_ms"]) EXPECT_LE(dt, 300.0) << "nothing older than the window's max age is fused";
  }
  EXPECT_GT(aged_out, 0) << r["totals"].dump();
  EXPECT_EQ(nodes[1]["summary"]["sweeps"].get<int>(), 60);
  fs::remove_all(d);
}

// Clock skew: one vehicle's clock runs 400 ms ahead, so its frames claim sweep starts in the
// others' future: rejected as from_future (beyond the 100 ms allowance), never fused with a
// negative delay; one 400 ms behind sends every frame after the others' deadlines: counted
// late or stale by the window, and whatever is fused has 0 <= dt <= max age.
TEST(FleetTest, ClockSkewIsHandledByValidationAndTheWindow) {
  const fs::path d = TempDir("fleetskew");
  const std::string suffix = "_w" + std::to_string(::getpid());
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 40 --startup 3 --link ideal "
                       "--skew 1:400 --skew 2:-400 --out " + d.string() + " --topic-suffix " + suffix + " > " + (d / "out.txt").string() + " 2>&1");
  ASSERT_EQ(rc, 0) << std::ifstream(d / "out.txt").rdbuf();
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  EXPECT_GT(r["totals"]["rejected"].value("from_future", 0), 10) << r["totals"].dump();
  const auto& w = r["nodes"][0]["summary"]["window"];
  EXPECT_GT(w["late"].get<int>() + w["stale"].get<int>(), 10) << w.dump();
  for (const auto& n : r["nodes"]) {
    EXPECT_EQ(n["summary"]["sweeps"].get<int>(), 40);
    for (double dt : n["summary"]["delta_t_ms"]) {
      EXPECT_GE(dt, 0.0);
      EXPECT_LE(dt, 300.0);
    }
  }
  fs::remove_all(d);
}

// A flooding publisher replays every frame it hears 100 times (new sequence numbers, 1 KB
// payloads with a valid CRC, valid in every other respect) from its own writer: the fleet's
// nodes named their writers (OUT/writers, writer_registry.h), so each receiver pinned every
// sender id to the sender's writers and every copy is an identity_conflict (nothing is
// rate-limited) — even where the flood pushed a sender's first frame out of a reader's history
// before the node took it (first-come binding then gave the id to the flooder: CI, a loaded
// host, 7834 copies rate-limited). The receivers fuse as many frames per sweep as in a clean
// run, and their deadline misses stay within 5 points of it (a loaded host moves them, not the flood).
// (With the full 30 KB payloads the flood is 270 MB/s of loopback traffic, which saturates
// a 2-core host by itself: docs/fleet.md.)
TEST(FleetTest, AFloodOfSpoofedCopiesIsRefusedAndCostsTheFleetNothing) {
  auto run = [&](bool flood, const std::string& tag) {
    const fs::path d = TempDir("flood" + tag);
    const std::string suffix = "_f" + tag + std::to_string(::getpid());
    std::atomic<bool> stop{false};
    std::atomic<int> sent{0};
    std::thread flooder;
    auto transport = CreateTransport(Vendor::kCyclone);
    EXPECT_TRUE(transport.ok());
    QosProfile rq = SensorStreamQos();
    rq.history_depth = 64;
    auto reader = (*transport)->CreateReader(TopicKind::kFeatureFrame, "v2v_features" + suffix, rq);
    auto writer = (*transport)->CreateWriter(TopicKind::kFeatureFrame, "v2v_features" + suffix, SensorStreamQos());
    EXPECT_TRUE(reader.ok() && writer.ok());
    if (flood) {
      flooder = std::thread([&] {
        std::vector<Received> got;
        while (!stop.load()) {
          (*reader)->WaitForData(20'000'000);
          got.clear();
          if (!(*reader)->Take(&got, 64).ok()) continue;
          for (const Received& r : got) {
            const auto* f = std::get_if<FeatureFrame>(&r.message);
            if (!f || f->header.seq >= 1'000'000) continue;  // not our own copies
            for (uint64_t i = 0; i < 100; ++i) {
              FeatureFrame copy = *f;
              copy.header.seq = 1'000'000 + f->header.seq * 100 + i;
              copy.header.sweep_start_ns += static_cast<int64_t>(i) + 1;  // time moves with seq: plausible
              copy.bitstream.resize(1000);
              copy.crc32c = Crc32c(copy.bitstream.data(), copy.bitstream.size());
              (void)(*writer)->Publish(copy);
              ++sent;
            }
          }
        }
      });
    }
    const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 40 --startup 3 --link ideal --out " +
                         d.string() + " --topic-suffix " + suffix + " > " + (d / "out.txt").string() + " 2>&1");
    stop.store(true);
    if (flooder.joinable()) flooder.join();
    EXPECT_EQ(rc, 0) << std::ifstream(d / "out.txt").rdbuf();
    nlohmann::json r = ReadJson(d / "report.json");
    if (flood) {
      EXPECT_GT(sent.load(), 1000);
    }
    fs::remove_all(d);
    return r;
  };
  const nlohmann::json clean = run(false, "c");
  const nlohmann::json flooded = run(true, "x");
  ASSERT_TRUE(clean.is_object() && flooded.is_object());
  EXPECT_EQ(clean["totals"]["rejected"].value("rate_limited", 0), 0);
  // The flooder speaks for senders whose own writers are bound: every copy is an
  // identity_conflict, refused before it can spend their rate budget.
  EXPECT_GT(flooded["totals"]["rejected"].value("identity_conflict", 0), 1000) << flooded["totals"].dump();
  EXPECT_EQ(flooded["totals"]["rejected"].value("rate_limited", 0), 0) << flooded["totals"].dump();
  std::printf("fused per sweep: clean %s, flooded %s\n", clean["totals"]["fused_per_sweep"].dump().c_str(),
              flooded["totals"]["fused_per_sweep"].dump().c_str());
  // ... and the readers' histories hold a burst of them, so no genuine frame is pushed out.
  EXPECT_GE(flooded["totals"]["fused_per_sweep"].get<double>(), 0.9 * clean["totals"]["fused_per_sweep"].get<double>())
      << "measured: the same (1.975 of 2 both ways); 10 % slack for a loaded host";
  // Idle host: 0 misses both ways; with two builds beside it, once more than 1 point more: a loaded
  // host's timing, not the flood's cost (that is docs/security.md's attack suite, measured).
  EXPECT_LE(flooded["totals"]["deadline_miss_rate"].get<double>(), clean["totals"]["deadline_miss_rate"].get<double>() + 0.05)
      << "clean " << clean["totals"]["deadline_miss_rate"] << ", flooded " << flooded["totals"]["deadline_miss_rate"];
  for (const auto& n : flooded["nodes"]) {
    EXPECT_EQ(n["summary"]["sweeps"].get<int>(), 40);
    EXPECT_EQ(n["summary"]["pinned_senders"].get<int>(), 2) << "both peers' writers named in OUT/writers";
  }
}

// The launcher dies without cleaning up (SIGKILL): its node processes must not outlive it.
TEST(FleetTest, NodesDieWithAKilledLauncher) {
  const fs::path d = TempDir("orphans");
  const std::string suffix = "_o" + std::to_string(::getpid());
  const pid_t launcher = fork();
  if (launcher == 0) {
    const std::string out = (d / "out.txt").string();
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(V2V_BINARY, V2V_BINARY, "fleet", "--method", "synthetic", "--sdvs", "3", "--frames", "200", "--startup", "2", "--out", d.string().c_str(),
          "--topic-suffix", suffix.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string nodes_dir = (fs::absolute(d) / "nodes").string() + "/";
  auto nodes_alive = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator("/proc")) {
      std::ifstream cmd(e.path() / "cmdline");
      std::string c((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
      // Each node runs `v2v node --spec OUT/nodes/vehicle_<id>.json`.
      n += c.find(nodes_dir) != std::string::npos && c.find("node") != std::string::npos;
    }
    return n;
  };
  for (int i = 0; i < 100 && nodes_alive() < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(nodes_alive(), 3);
  ::kill(launcher, SIGKILL);
  waitpid(launcher, nullptr, 0);
  for (int i = 0; i < 100 && nodes_alive() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(nodes_alive(), 0) << "orphaned node processes";
  fs::remove_all(d);
}

// A rogue publisher sends one malformed frame of every validation class; the node rejects
// each with its reason, keeps running and finishes every sweep.
TEST(FleetTest, RogueFramesAreRejectedWithReasonsAndTheNodeKeepsRunning) {
  const fs::path d = TempDir("rogue");
  const std::string suffix = "_r" + std::to_string(::getpid());
  const int64_t epoch = SimClock::WallNowNs() + 3'000'000'000LL;
  // Vehicle ids come from the default scenario; any moving actor works as the node.
  const std::string node_cmd = std::string(V2V_BINARY) + " node --method synthetic --seed 300000 --id 0 --fleet 0,5 --frames 40 --epoch-ns " +
                               std::to_string(epoch) + " --link ideal --topic-suffix " + suffix + " --metrics " +
                               (d / "node.jsonl").string() + " > " + (d / "node.log").string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", node_cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  auto transport = CreateTransport(Vendor::kFastDds);
  ASSERT_TRUE(transport.ok());
  auto writer = (*transport)->CreateWriter(TopicKind::kFeatureFrame, std::string("v2v_features") + suffix, SensorStreamQos());
  ASSERT_TRUE(writer.ok());
  const SimClock clock(epoch, 1.0);
  clock.SleepUntil(1'000'000'000);  // the node runs from sim 0 to 4 s
  auto good = [&](uint64_t seq) {
    FeatureFrame f;
    f.header.sender_id = 5;
    f.header.seq = seq;
    f.header.sweep_start_ns = clock.NowNs() - 50'000'000;
    f.header.pose = {1, 2, 0, 1, 0, 0, 0};
    f.codec_id = 1;
    f.channels = 8, f.height = 8, f.width = 8;
    f.bitstream.assign(500, 3);
    f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
    return f;
  };
  std::vector<std::pair<std::string, std::function<void(FeatureFrame&)>>> rogues = {
      {"too_large", [](FeatureFrame& f) { f.bitstream.assign(5u << 20, 1); }},
      {"empty_payload", [](FeatureFrame& f) { f.bitstream.clear(); }},
      {"bad_version", [](FeatureFrame& f) { f.header.version_major = 7; }},
      {"unknown_codec", [](FeatureFrame& f) { f.codec_id = 99; }},
      {"bad_shape", [](FeatureFrame& f) { f.height = 0; }},
      {"bad_crc", [](FeatureFrame& f) { f.crc32c ^= 1; }},
      {"non_finite_pose", [](FeatureFrame& f) { f.header.pose.qx = NAN; }},
      {"pose_out_of_bounds", [](FeatureFrame& f) { f.header.pose.x = 1e12; }},
      {"from_future", [](FeatureFrame& f) { f.header.sweep_start_ns += 10'000'000'000LL; }},
      {"too_old", [](FeatureFrame& f) { f.header.sweep_start_ns -= 10'000'000'000LL; }},
      {"unknown_sender", [](FeatureFrame& f) { f.header.sender_id = 4242; }},
      {"own_message", [](FeatureFrame& f) { f.header.sender_id = 0; }},  // another writer claiming the node's id
  };
  uint64_t seq = 0;
  for (int round = 0; round < 3; ++round) {  // best effort: send each class a few times
    for (auto& [name, mutate] : rogues) {
      FeatureFrame f = good(seq++);
      mutate(f);
      ASSERT_TRUE((*writer)->Publish(f).ok()) << name;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // A valid frame, then a different one under the same (sender, seq): the first wins.
    FeatureFrame first = good(seq), copy = good(seq);
    ++seq;
    copy.bitstream.assign(700, 9);
    copy.crc32c = Crc32c(copy.bitstream.data(), copy.bitstream.size());
    ASSERT_TRUE((*writer)->Publish(first).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE((*writer)->Publish(copy).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << std::ifstream(d / "node.log").rdbuf();
  const nlohmann::json s = LastJsonLine(d / "node.jsonl");
  ASSERT_TRUE(s.is_object()) << std::ifstream(d / "node.log").rdbuf();
  EXPECT_EQ(s["sweeps"].get<int>(), 40);
  for (auto& [name, mutate] : rogues) EXPECT_GE(s["rejected"].value(name, 0), 1) << name;
  EXPECT_GE(s["rejected"].value("duplicate", 0), 1);
  // Every sample counted once, by where it ended.
  const nlohmann::json& a = s["accounting"];
  EXPECT_TRUE(a["balanced"].get<bool>()) << a.dump();
  uint64_t by_reason = 0;
  for (const auto& [why, count] : s["rejected"].items()) by_reason += count.get<uint64_t>();
  EXPECT_EQ(a["rejected"].get<uint64_t>(), by_reason);
  EXPECT_EQ(a["received"].get<uint64_t>(), s["received_samples"].get<uint64_t>());
  // Each sweep's line says what was rejected since the one before: over the run (the rogues
  // came in its first half), the summary's counts.
  std::map<std::string, uint64_t> per_sweep;
  std::ifstream lines(d / "node.jsonl");
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["type"] != "sweep") continue;
    for (const auto& [why, count] : j["rejected"].items()) per_sweep[why] += count.get<uint64_t>();
    EXPECT_TRUE(j["link_drops"].empty()) << "--link ideal drops nothing";
  }
  for (const auto& [why, count] : s["rejected"].items()) EXPECT_EQ(per_sweep[why], count.get<uint64_t>()) << why;
  EXPECT_EQ(per_sweep.size(), s["rejected"].size());
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::runtime
