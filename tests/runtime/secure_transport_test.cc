// DDS Security through the runtime's Transport, for both vendors and both cross-vendor
// directions: a fleet PKI made by deploy/security/make_fleet_pki.sh, then who can read,
// who can inject, who may publish where.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "runtime/transport/security.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {
namespace {

// One PKI for the whole test program (the script is idempotent).
const std::string& PkiDir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/v2v_secure_transport_test_" + std::to_string(::getpid());
    const std::string cmd = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh " + d +
                            " 3 --test-identities >/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::atexit([] { (void)!std::system(("rm -rf /tmp/v2v_secure_transport_test_" + std::to_string(::getpid())).c_str()); });
    return d;
  }();
  return dir;
}

// A domain of its own per test program, so parallel test programs never meet.
// (Fixed before the peers fork: they must share it.)
int TestDomain() {
  static const int domain = 100 + ::getpid() % 100;
  return domain;
}

StatusOr<std::unique_ptr<Transport>> Participant(Vendor v, const std::string& identity) {
  TransportOptions o;
  o.domain_id = TestDomain();
  if (!identity.empty()) {
    V2V_ASSIGN_OR_RETURN(o.security, FleetPkiIdentity(PkiDir(), identity));
  }
  return CreateTransport(v, o);
}

QosProfile Stream(const std::string& partition) {
  QosProfile q = QosProfileByName("reliable_stream").value();
  q.partition = partition;
  return q;
}

FeatureFrame Features(uint32_t sender, uint64_t seq) {
  FeatureFrame f;
  f.header.sender_id = sender;
  f.header.seq = seq;
  f.header.sweep_start_ns = 1'000'000'000 + static_cast<int64_t>(seq) * 100'000'000;
  f.channels = 1, f.height = 1, f.width = 1;
  f.bitstream.assign(30'000, static_cast<uint8_t>(seq));
  return f;
}

// Cyclone 0.10.2 checks every secure participant of a process against the permissions of
// the first one in that domain (measured: a second participant's allowed writer is refused),
// and a real fleet runs one vehicle per process anyway: every participant here lives in a
// forked child that touches DDS first, runs for `seconds`, and reports what it saw.
struct PeerSpec {
  Vendor vendor;
  std::string identity;           // "" = no security at all
  std::string write_partition;    // publishes features here (nullopt-like: "-" = no writer)
  uint32_t sender = 0;
  uint64_t seq_base = 0;
  double seconds = 4.0;
};
struct PeerReport {
  bool started = false, writer_ok = false;
  int matched = 0;
  size_t got_fleet = 0;      // frames with seq < 5000 (written by fleet members)
  size_t got_outsider = 0;   // frames with seq >= 5000 (written by outsiders)
  std::string partitions;    // distinct writer partitions seen, space-separated
};

PeerReport RunPeer(const PeerSpec& p) {
  PeerReport rep;
  auto t = Participant(p.vendor, p.identity);
  if (!t.ok()) return rep;
  rep.started = true;
  std::unique_ptr<Writer> w;
  if (p.write_partition != "-") {
    auto wr = (*t)->CreateWriter(TopicKind::kFeatureFrame, "v2v_features", Stream(p.write_partition));
    rep.writer_ok = wr.ok();
    if (wr.ok()) w = std::move(*wr);
  }
  auto r = (*t)->CreateReader(TopicKind::kFeatureFrame, "v2v_features", Stream(kAnyVehiclePartition));
  if (!r.ok()) return rep;
  std::vector<Received> got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(p.seconds);
  auto next = std::chrono::steady_clock::now();
  for (uint64_t seq = 0; std::chrono::steady_clock::now() < end; ++seq) {  // 20 Hz: < 1000 frames
    if (w) (void)w->Publish(Features(p.sender, p.seq_base + seq));
    next += std::chrono::milliseconds(50);
    while (std::chrono::steady_clock::now() < next) {
      (*r)->WaitForData(10'000'000);
      (void)(*r)->Take(&got, 64);
    }
  }
  rep.matched = (*r)->GetStatus().matched;
  for (const Received& m : got) {
    const auto& f = std::get<FeatureFrame>(m.message);
    if (f.header.seq >= p.seq_base && f.header.seq < p.seq_base + 1000) continue;  // own frames
    (f.header.seq >= 5000 ? rep.got_outsider : rep.got_fleet)++;
    if (rep.partitions.find(m.info.writer_partition) == std::string::npos)
      rep.partitions += (rep.partitions.empty() ? "" : " ") + m.info.writer_partition;
  }
  return rep;
}

// Runs the peers concurrently, each in its own process.
std::vector<PeerReport> RunPeers(const std::vector<PeerSpec>& specs) {
  (void)PkiDir();  // before forking: the children share both
  (void)TestDomain();
  std::vector<std::pair<pid_t, int>> kids;
  for (const PeerSpec& s : specs) {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      const PeerReport r = RunPeer(s);
      const std::string line = std::to_string(r.started) + " " + std::to_string(r.writer_ok) + " " +
                               std::to_string(r.matched) + " " + std::to_string(r.got_fleet) + " " +
                               std::to_string(r.got_outsider) + " " + r.partitions;
      (void)!::write(fds[1], line.data(), line.size());
      ::_exit(0);
    }
    ::close(fds[1]);
    kids.emplace_back(pid, fds[0]);
  }
  std::vector<PeerReport> out;
  for (auto [pid, fd] : kids) {
    std::string text;
    char buf[512];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
    ::close(fd);
    int status = 0;
    ::waitpid(pid, &status, 0);
    PeerReport r;
    int started = 0, writer_ok = 0;
    char parts[256] = {0};
    const int n = std::sscanf(text.c_str(), "%d %d %d %zu %zu %255[^\n]", &started, &writer_ok, &r.matched,
                              &r.got_fleet, &r.got_outsider, parts);
    EXPECT_GE(n, 5) << "peer process reported '" << text << "'";
    r.started = started, r.writer_ok = writer_ok, r.partitions = parts;
    out.push_back(r);
  }
  return out;
}

TEST(SecurityFilesTest, FleetPkiIdentityNamesTheMissingFile) {
  auto ok = FleetPkiIdentity(PkiDir(), "vehicle_1");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_NE(ok->permissions.find("vehicle_1/permissions.p7s"), std::string::npos);
  auto rogue = FleetPkiIdentity(PkiDir(), "rogue/vehicle_0");
  ASSERT_TRUE(rogue.ok()) << rogue.status();
  EXPECT_NE(rogue->identity_ca.find("rogue/ca.pem"), std::string::npos);
  auto missing = FleetPkiIdentity(PkiDir(), "vehicle_9");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("make_fleet_pki.sh"), std::string::npos);
  EXPECT_FALSE(FleetPkiIdentity(PkiDir(), "../etc").ok());
  EXPECT_EQ(VehicleOfPartition("sdv_12"), 12u);
  EXPECT_FALSE(VehicleOfPartition("sdv_").has_value());
  EXPECT_FALSE(VehicleOfPartition("sdv_1x").has_value());
  EXPECT_FALSE(VehicleOfPartition("sdv_99999999999").has_value());
  EXPECT_EQ(VehiclePartition(3), "sdv_3");
}

class SecureTransportTest : public ::testing::TestWithParam<Vendor> {};

TEST_P(SecureTransportTest, VehiclesExchangeFramesAndTheWriterPartitionIsKnown) {
  const Vendor v = GetParam();
  const auto r = RunPeers({{v, "vehicle_0", VehiclePartition(0), 0, 0}, {v, "vehicle_1", VehiclePartition(1), 1, 1000}});
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE("vehicle_" + std::to_string(i));
    EXPECT_TRUE(r[i].started);
    EXPECT_TRUE(r[i].writer_ok);
    EXPECT_GE(r[i].got_fleet, 10u) << "secure discovery or data did not get through";
    EXPECT_EQ(r[i].partitions, VehiclePartition(1 - i));
  }
}

// No certificate, another CA's certificate (with its own governance and permissions), an
// expired certificate, each from both vendors: nothing read, nothing injected. A participant
// whose own credentials fail validation may not even start.
TEST_P(SecureTransportTest, OutsidersCannotReadOrInject) {
  const Vendor v = GetParam();
  std::vector<PeerSpec> specs = {{v, "vehicle_0", VehiclePartition(0), 0, 0, 5.0},
                                 {v, "vehicle_1", VehiclePartition(1), 1, 1000, 5.0}};
  const std::vector<std::string> outsiders = {"", "rogue/vehicle_0", "vehicle_expired"};
  uint64_t base = 5000;
  for (Vendor ov : {Vendor::kCyclone, Vendor::kFastDds})
    for (const std::string& id : outsiders) specs.push_back({ov, id, VehiclePartition(0), 0, base += 1000, 5.0});
  const auto r = RunPeers(specs);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE("fleet vehicle_" + std::to_string(i));
    EXPECT_GE(r[i].got_fleet, 10u) << "the fleet itself stopped talking";
    EXPECT_EQ(r[i].got_outsider, 0u) << "an outsider injected into the fleet";
    EXPECT_EQ(r[i].partitions, VehiclePartition(1 - i));
  }
  for (size_t k = 2; k < r.size(); ++k) {
    const std::string who = std::string(VendorName(specs[k].vendor)) + " '" + specs[k].identity + "'";
    SCOPED_TRACE("outsider " + who);
    if (!r[k].started) {
      EXPECT_EQ(specs[k].identity, "vehicle_expired") << "only the expired identity may be refused at start";
      continue;
    }
    EXPECT_EQ(r[k].got_fleet, 0u) << "an outsider read fleet data";
  }
}

TEST_P(SecureTransportTest, PermissionsBindPublishingToTheVehiclesOwnPartition) {
  const Vendor v = GetParam();
  const auto r = RunPeers({{v, "observer", VehiclePartition(0), 0, 0, 0.1},
                           {v, "vehicle_1", VehiclePartition(0), 1, 0, 0.1},
                           {v, "vehicle_1", "", 1, 0, 0.1},
                           {v, "vehicle_1", VehiclePartition(1), 1, 0, 0.1}});
  for (const auto& x : r) EXPECT_TRUE(x.started);
  EXPECT_FALSE(r[0].writer_ok) << "an observer may not publish features";
  EXPECT_FALSE(r[1].writer_ok) << "vehicle_1 may not write as vehicle 0";
  EXPECT_FALSE(r[2].writer_ok) << "vehicle_1 may not write outside its partition";
  EXPECT_TRUE(r[3].writer_ok) << "vehicle_1 writes in its own partition";
}

// Measured with Debian's Cyclone DDS 0.10.2 and Fast DDS 2.9.1: the secure handshake between
// the two vendors fails (Cyclone: "Begin handshake reply failed: Failed to convert octet
// sequence to ASN1 integer" — the two encode the DH public key differently, and Fast DDS 2.9
// has no setting for the key agreement), so a secure fleet must be single-vendor. This test
// shows the failure; if a library upgrade fixes it, it fails and docs/security.md must change.
TEST(SecureCrossVendorTest, CycloneAndFastDdsDoNotCompleteTheSecureHandshake) {
  const auto r = RunPeers({{Vendor::kCyclone, "vehicle_0", VehiclePartition(0), 0, 0, 5.0},
                           {Vendor::kFastDds, "vehicle_1", VehiclePartition(1), 1, 1000, 5.0}});
  ASSERT_TRUE(r[0].started && r[1].started && r[0].writer_ok && r[1].writer_ok);
  EXPECT_EQ(r[0].got_fleet, 0u);
  EXPECT_EQ(r[1].got_fleet, 0u);
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecureTransportTest, ::testing::Values(Vendor::kCyclone, Vendor::kFastDds),
                         [](const ::testing::TestParamInfo<Vendor>& p) { return std::string(VendorName(p.param)); });

}  // namespace
}  // namespace v2v::runtime
