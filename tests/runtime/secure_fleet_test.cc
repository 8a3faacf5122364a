// Multi-process integration under DDS Security: a secure `v2v fleet` for both vendors, and
// one secure `v2v node` facing a valid vehicle that speaks for another, floods, and an
// outsider without credentials.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/crc32c.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/security.h"
#include "runtime/transport/transport.h"
#include "tests/runtime/process_test_util.h"

namespace v2v::runtime {
namespace {

namespace fs = std::filesystem;

using test_util::LastJsonLine;
using test_util::ReadJson;
using test_util::Shell;
using test_util::TempDir;

class SecureFleetTest : public ::testing::TestWithParam<std::string> {};

// `v2v fleet --secure` makes the PKI for the fleet's SDVs and runs it authenticated and
// encrypted; frames are exchanged and fused as in plain DDS, none is rejected.
TEST_P(SecureFleetTest, ThreeSecureNodesExchangeAndFuse) {
  const fs::path d = TempDir("secure_fleet_" + GetParam());
  const std::string suffix = "_s" + GetParam() + std::to_string(::getpid());
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 20 --startup 4 --dds " + GetParam() +
                       " --secure " + (d / "pki").string() + " --out " + d.string() + " --topic-suffix " + suffix + " > " +
                       (d / "out.txt").string() + " 2>&1");
  ASSERT_EQ(rc, 0) << std::ifstream(d / "out.txt").rdbuf();
  const nlohmann::json r = ReadJson(d / "report.json");
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["totals"]["all_ok"].get<bool>());
  EXPECT_EQ(r["totals"]["sweeps"].get<int>(), 60);
  EXPECT_GT(r["totals"]["fused_per_sweep"].get<double>(), 0.5);
  EXPECT_TRUE(r["totals"]["rejected"].empty()) << r["totals"]["rejected"].dump();
  EXPECT_TRUE(fs::exists(d / "pki" / "observer" / "cert.pem"));
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecureFleetTest, ::testing::Values("cyclone", "fastdds"));

// One secure node (vehicle_0, fleet 0,5,7). The test process holds vehicle_5's valid
// credentials: its genuine frames are fused; frames in which it claims to be vehicle 7 are
// rejected as identity_mismatch; a flood is refused (off_period, rate_limited) without costing the node its
// deadlines. A participant without credentials, publishing the same topic, is never heard.
TEST(SecureNodeTest, AValidVehicleCannotSpeakForAnotherAndIsThrottled) {
  const fs::path d = TempDir("secure_node");
  const std::string pki = (d / "pki").string();
  ASSERT_EQ(Shell(std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh " + pki + " 0,5,7 > /dev/null"), 0);
  const std::string suffix = "_sn" + std::to_string(::getpid());
  const int64_t epoch = SimClock::WallNowNs() + 4'000'000'000LL;
  const std::string node_cmd = std::string(V2V_BINARY) + " node --method synthetic --seed 300000 --id 0 --fleet 0,5,7 --frames 50 --epoch-ns " +
                               std::to_string(epoch) + " --link ideal --secure " + pki + " --topic-suffix " + suffix +
                               " --metrics " + (d / "node.jsonl").string() + " > " + (d / "node.log").string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", node_cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string topic = std::string("v2v_features") + suffix;
  // The outsider: plain DDS in another process (a fork that touches DDS first), same topic.
  const pid_t outsider = fork();
  if (outsider == 0) {
    auto plain = CreateTransport(Vendor::kFastDds);
    if (!plain.ok()) _exit(1);
    QosProfile q = SensorStreamQos();
    q.partition = VehiclePartition(5);
    auto w = (*plain)->CreateWriter(TopicKind::kFeatureFrame, topic, q);
    if (!w.ok()) _exit(1);
    const SimClock clock(epoch, 1.0);
    for (uint64_t seq = 1'000'000; clock.NowNs() < 4'500'000'000LL; ++seq) {
      FeatureFrame f;
      f.header.sender_id = 5, f.header.seq = seq, f.header.sweep_start_ns = clock.NowNs() - 50'000'000;
      f.header.pose = {1, 2, 0, 1, 0, 0, 0};
      f.codec_id = 1, f.channels = 8, f.height = 8, f.width = 8;
      f.bitstream.assign(500, 9);
      f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
      (void)(*w)->Publish(f);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    _exit(0);
  }

  TransportOptions vehicle5;
  auto files = FleetPkiIdentity(pki, "vehicle_5");
  ASSERT_TRUE(files.ok()) << files.status();
  vehicle5.security = *files;
  auto secure = CreateTransport(Vendor::kCyclone, vehicle5);
  ASSERT_TRUE(secure.ok()) << secure.status();
  QosProfile wq = SensorStreamQos();
  wq.partition = VehiclePartition(5);
  auto writer = (*secure)->CreateWriter(TopicKind::kFeatureFrame, topic, wq);
  ASSERT_TRUE(writer.ok()) << writer.status();
  const SimClock clock(epoch, 1.0);
  std::map<uint32_t, uint64_t> seq;  // per sender (idl/v2v_messages.idl)
  int genuine = 0, spoofed = 0, flood = 0;
  auto frame = [&](uint32_t claimed) {
    FeatureFrame f;
    f.header.sender_id = claimed;
    f.header.seq = seq[claimed]++;
    f.header.sweep_start_ns = clock.NowNs() - 50'000'000;
    f.header.pose = {1, 2, 0, 1, 0, 0, 0};
    f.codec_id = 1;
    f.channels = 8, f.height = 8, f.width = 8;
    f.bitstream.assign(500, 3);
    f.crc32c = Crc32c(f.bitstream.data(), f.bitstream.size());
    return f;
  };
  // sim 0.5..2.5 s: one genuine and one spoofed frame per sweep.
  clock.SleepUntil(500'000'000);
  while (clock.NowNs() < 2'500'000'000LL) {
    ASSERT_TRUE((*writer)->Publish(frame(5)).ok());
    ++genuine;
    ASSERT_TRUE((*writer)->Publish(frame(7)).ok());
    ++spoofed;
    clock.SleepUntil(clock.NowNs() + 100'000'000);
  }
  // sim 2.5..3.5 s: a flood of genuine-looking frames, 10x the allowed rate.
  while (clock.NowNs() < 3'500'000'000LL) {
    FeatureFrame f = frame(5);
    (void)(*writer)->Publish(f);
    ++flood;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  int ostatus = 0;
  waitpid(outsider, &ostatus, 0);
  EXPECT_TRUE(WIFEXITED(ostatus) && WEXITSTATUS(ostatus) == 0) << "the outsider could not even publish in plain DDS";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << std::ifstream(d / "node.log").rdbuf();
  const nlohmann::json s = LastJsonLine(d / "node.jsonl");
  ASSERT_TRUE(s.is_object()) << std::ifstream(d / "node.log").rdbuf();
  std::printf("sent genuine %d, spoofed %d, flood %d; node: received %d, fused %d, rejected %s, misses %d\n", genuine,
              spoofed, flood, s["received_samples"].get<int>(), s["fused_frames"].get<int>(), s["rejected"].dump().c_str(),
              s["deadline_misses"].get<int>());
  EXPECT_EQ(s["sweeps"].get<int>(), 50);
  EXPECT_GE(s["rejected"].value("identity_mismatch", 0), spoofed / 2) << s["rejected"].dump();
  // The flood's frames are 5 ms apart with consecutive seqs: off the sweep period's grid
  // (off_period) before the rate limiter would count them; refused either way.
  EXPECT_GE(s["rejected"].value("rate_limited", 0) + s["rejected"].value("off_period", 0), flood / 2) << s["rejected"].dump();
  EXPECT_GE(s["fused_frames"].get<int>(), genuine / 2) << "genuine frames of a valid vehicle must be fused";
  // Everything the node received came from vehicle_5's credentials: nothing of the outsider's
  // ~400 frames (which would also pass every format check).
  EXPECT_LE(s["received_samples"].get<int>(), genuine + spoofed + flood);
  EXPECT_LE(s["deadline_misses"].get<int>(), 2) << "the flood must not cost the node its deadlines";
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::runtime
