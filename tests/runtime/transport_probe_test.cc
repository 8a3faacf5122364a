// The transport probe between two real processes: this test binary is its own peer (run with
// --probe-peer it is the reader and exits; otherwise it runs the tests).
#include "runtime/bench/transport_probe.h"
#include "runtime/bench/transport_bench.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

namespace v2v::runtime {
namespace {

std::string g_self;

ProbePeerCommand SelfAsPeer() {
  return [](const ProbeOptions& o, const std::string& out) {
    return std::vector<std::string>{g_self, "--probe-peer", VendorName(o.vendor), o.raw ? "raw" : "ours", o.topic,
                                    std::to_string(o.frames), out};
  };
}

class TransportProbeTest : public ::testing::TestWithParam<std::pair<Vendor, bool>> {};

TEST_P(TransportProbeTest, EveryFrameArrivesWithItsOneWayLatencyAndBothSidesCpu) {
  ProbeOptions o;
  o.vendor = GetParam().first;
  o.raw = GetParam().second;
  o.bytes = 2000;
  o.frames = 15;
  o.rate_hz = 50;
  o.topic = std::string("probe_") + VendorName(o.vendor) + (o.raw ? "_raw_" : "_ours_") + std::to_string(::getpid());
  const auto r = RunTransportProbe(o, SelfAsPeer());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GE(r->latency_ms.size(), 14u) << "best effort on loopback: at most one lost";
  EXPECT_EQ(r->reader_frames, static_cast<int>(r->latency_ms.size()));
  for (double ms : r->latency_ms) {
    EXPECT_GE(ms, 0.0);
    EXPECT_LT(ms, 5000.0);
  }
  EXPECT_GT(r->writer_cpu_ms, 0.0);
  EXPECT_GE(r->reader_cpu_ms, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Paths, TransportProbeTest,
                         ::testing::Values(std::make_pair(Vendor::kCyclone, false), std::make_pair(Vendor::kCyclone, true),
                                           std::make_pair(Vendor::kFastDds, false)),
                         [](const auto& p) { return std::string(VendorName(p.param.first)) + (p.param.second ? "_raw" : "_ours"); });

TEST(TransportProbeErrorsTest, APeerThatCannotStartOrBadOptionsAreErrors) {
  ProbeOptions o;
  o.frames = 3;
  o.topic = "probe_missing_" + std::to_string(::getpid());
  const auto missing = RunTransportProbe(o, [](const ProbeOptions&, const std::string&) {
    return std::vector<std::string>{"/nonexistent/peer"};
  });
  EXPECT_FALSE(missing.ok());
  o.frames = 0;
  EXPECT_FALSE(RunTransportProbe(o, SelfAsPeer()).ok());
}

TEST(TransportBenchTest, EveryVendorAndPathIsARowWithOursAgainstRaw) {
  TransportBenchOptions o;
  o.sizes = {2000};
  o.frames = 5;
  o.topic_prefix = "bench_test_" + std::to_string(::getpid());
  int calls = 0;
  const auto r = BenchTransport(o, SelfAsPeer(), [&](int done, int total) {
    ++calls;
    EXPECT_EQ(done, calls);
    EXPECT_EQ(total, 4);
  });
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(calls, 4);
  const nlohmann::json j = nlohmann::json::parse(r->json);
  ASSERT_EQ(j["results"].size(), 4u);
  for (const auto& row : j["results"]) {
    EXPECT_EQ(row["bytes"], 2000);
    EXPECT_EQ(row["overhead_ratio"].is_null(), row["path"] == "raw") << row.dump();
    EXPECT_GE(row["received"].get<int>(), 4) << row.dump();
  }
  EXPECT_NE(r->table.find("| fastdds | 2 KB | v2v Transport |"), std::string::npos) << r->table;
  EXPECT_FALSE(j.contains("host"));
}

TEST(TransportBenchTest, BadSizesAndAFailingPeerAreErrors) {
  EXPECT_EQ(*ParseFrameSizes("30000,300000"), (std::vector<size_t>{30000, 300000}));
  for (const char* bad : {"", "30000,", "x", "-5", "0", "5000000", "30000;1"}) EXPECT_FALSE(ParseFrameSizes(bad).ok()) << bad;
  TransportBenchOptions o;
  o.sizes = {1000};
  o.frames = 3;
  const auto r = BenchTransport(o, [](const ProbeOptions&, const std::string&) { return std::vector<std::string>{"/nonexistent/peer"}; });
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace v2v::runtime

int main(int argc, char** argv) {
  if (argc == 7 && std::strcmp(argv[1], "--probe-peer") == 0) {
    v2v::runtime::ProbeOptions o;
    o.vendor = v2v::runtime::ParseVendor(argv[2]).value();
    o.raw = std::strcmp(argv[3], "raw") == 0;
    o.topic = argv[4];
    o.frames = std::atoi(argv[5]);
    const v2v::Status s = v2v::runtime::RunProbeReader(o, argv[6]);
    if (!s.ok()) std::fprintf(stderr, "probe peer: %s\n", s.message().c_str());
    return s.ok() ? 0 : 1;
  }
  v2v::runtime::g_self = argv[0];
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
