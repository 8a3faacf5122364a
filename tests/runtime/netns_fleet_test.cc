// The fleet over several "hosts": one network namespace per vehicle, veth pairs to a
// bridge, DDS discovery across them (Cyclone, unicast to each vehicle's address), and a tbf
// qdisc capping each vehicle's egress (deploy/netns/fleet_netns.sh). Needs root and
// network namespaces; skipped where the kernel or the container does not allow them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

int Shell(const std::string& cmd) { return std::system(cmd.c_str()); }

bool CanMakeNamespaces() {
  if (::geteuid() != 0) return false;
  const std::string p = "v2vprobe" + std::to_string(::getpid());
  const bool ok = Shell("ip netns add " + p + " 2>/dev/null && ip link add " + p + "b type bridge 2>/dev/null && "
                        "ip link add " + p + "v type veth peer name " + p + "w 2>/dev/null && which tc >/dev/null") == 0;
  Shell("ip link del " + p + "v 2>/dev/null; ip link del " + p + "b 2>/dev/null; ip netns del " + p + " 2>/dev/null");
  return ok;
}

nlohmann::json RunFleet(const std::string& rate, const fs::path& dir) {
  const std::string script = std::string(V2V_SOURCE_DIR) + "/deploy/netns/fleet_netns.sh";
  fs::create_directories(dir);
  EXPECT_EQ(Shell("bash " + script + " up 3 " + rate + " " + dir.string() + " > " + (dir / "netns.txt").string() + " 2>&1"), 0)
      << std::ifstream(dir / "netns.txt").rdbuf();
  const int rc = Shell(std::string(V2V_BINARY) + " fleet --method synthetic --sdvs 3 --frames 30 --startup 4 --link ideal "
                       "--dds cyclone --netns-prefix v2vns --dds-config " + (dir / "cyclonedds.xml").string() + " --out " +
                       (dir / "fleet").string() + " > " + (dir / "fleet.txt").string() + " 2>&1");
  Shell("bash " + script + " down 3 > /dev/null 2>&1");
  EXPECT_EQ(rc, 0) << std::ifstream(dir / "fleet.txt").rdbuf();
  std::ifstream in(dir / "fleet" / "report.json");
  return nlohmann::json::parse(in, nullptr, false);
}

TEST(NetnsFleetTest, VehiclesInSeparateNamespacesDiscoverEachOtherAndTbfCapsTheirRate) {
  if (!CanMakeNamespaces()) GTEST_SKIP() << "needs root, network namespaces, bridges, veth and tc";
  const fs::path dir = fs::temp_directory_path() / ("v2v_netns_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const nlohmann::json open = RunFleet("none", dir / "open");
  ASSERT_TRUE(open.is_object());
  EXPECT_TRUE(open["totals"]["all_ok"].get<bool>());
  EXPECT_GT(open["totals"]["fused_per_sweep"].get<double>(), 1.5) << "ideal link: both others fused almost every sweep";
  // 30 KB frames at 10 Hz are 2.4 Mbit/s per vehicle: a 1 Mbit/s tbf lets well under half through.
  const nlohmann::json capped = RunFleet("1mbit", dir / "capped");
  ASSERT_TRUE(capped.is_object());
  uint64_t heard_open = 0, heard_capped = 0;
  for (const auto& n : open["nodes"]) heard_open += n["summary"]["received_samples"].get<uint64_t>();
  for (const auto& n : capped["nodes"]) heard_capped += n["summary"]["received_samples"].get<uint64_t>();
  EXPECT_GT(heard_open, 150u) << "3 vehicles x 2 senders x 30 sweeps";
  EXPECT_LT(heard_capped * 2, heard_open) << "tbf caps each vehicle's egress";
  EXPECT_GT(heard_capped, 0u);
  fs::remove_all(dir);
}

}  // namespace
