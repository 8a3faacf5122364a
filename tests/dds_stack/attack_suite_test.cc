// The attack suite (issue 25): a rogue participant built from the IDL alone
// (tests/dds_stack/idl_attacker_cyclone.cpp) runs every attack class in turn — flood,
// pre-start poisoning, replay under a current header, spoofed id, oversized, malformed —
// against a live 3-SDV fleet, plain and secure, and the victims are compared with an
// unattacked run of the same scenario. Plain: every genuine frame is accepted (or was never
// seen), nothing forged is, each forgery has its reason, fused frames per sweep stay within
// 5 %. Secure: the outsider changes nothing at all. (Synthetic frames keep the fleets cheap; the
// same attacks on V2VNet + codec fleets, with AP: deploy/attack_suite.sh, docs/security.md.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/cli_run.h"
#include "tests/dds_stack/stack_programs.h"

namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 30;

struct AttackedRun {
  nlohmann::json report;
  std::string attacker;  // its output
  std::string fleet;     // the launcher's
};

// A synthetic fleet of 3 SDVs (`secure`: under DDS Security), attacked by `attack` ("" none).
AttackedRun RunFleet(const std::string& tag, const std::string& attack, bool secure) {
  const fs::path out = fs::temp_directory_path() / ("v2v_attack_" + tag + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string suffix = "_atk" + tag + std::to_string(::getpid());
  AttackedRun r;
  std::thread fleet([&] {
    r.fleet = v2v::testing_support::V2v("fleet --method synthetic --sdvs 3 --frames " + std::to_string(kFrames) +
                                        " --startup 6 --link ideal --no-score --topic-suffix " + suffix + " --out " + out.string() +
                                        (secure ? " --secure " + (out / "pki").string() : std::string()))
                  .output;
  });
  if (!attack.empty()) {
    const std::vector<std::string> ids = FleetIds(out, 3);
    std::string list;
    for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
    const std::string dds = std::string(V2V_SOURCE_DIR) + "/deploy/dds/";
    // From now (the nodes just spawned) through the startup and the fleet's 3 s of sweeps.
    r.attacker = Listen("CYCLONEDDS_URI=file://" + dds + "cyclonedds.xml " IDL_ATTACKER " " + attack + " 10 v2v_features" + suffix +
                        " " + list + " 200")
                     .output;
  }
  fleet.join();
  std::ifstream in(out / "report.json");
  r.report = nlohmann::json::parse(in, nullptr, false);
  fs::remove_all(out);
  return r;
}

long Sent(const std::string& attacker, const std::string& cls) {
  std::smatch m;
  return std::regex_search(attacker, m, std::regex(" " + cls + " (\\d+)")) ? std::stol(m[1]) : 0;
}

TEST(AttackSuiteTest, EveryAttackClassIsRefusedByReasonAndCostsAPlainFleetNoGenuineFrame) {
  const AttackedRun clean = RunFleet("c", "", false);
  const AttackedRun attacked = RunFleet("a", "all", false);
  ASSERT_TRUE(clean.report.is_object()) << clean.fleet;
  ASSERT_TRUE(attacked.report.is_object()) << attacked.fleet;
  std::printf("%s", attacked.attacker.c_str());
  ASSERT_NE(attacked.attacker.find("(heard 3 senders)"), std::string::npos) << attacked.attacker;
  for (const char* cls : {"flood", "prestart", "replay", "spoof", "malformed"})
    EXPECT_GT(Sent(attacked.attacker, cls), 20) << cls << ": " << attacked.attacker;
  EXPECT_GT(Sent(attacked.attacker, "oversize"), 4) << "2 per second";

  const nlohmann::json& totals = attacked.report["totals"];
  const nlohmann::json& why = totals["rejected"];
  std::printf("rejected: %s\n", why.dump().c_str());
  // Each class where the fleet's checks put it (malformed: one reason per kind).
  for (const char* reason : {"before_start", "identity_conflict", "own_message", "bad_crc", "empty_payload", "bad_version",
                             "unknown_codec", "bad_shape", "unknown_sender", "non_finite_pose", "from_future"})
    EXPECT_GT(why.value(reason, 0), 0) << reason << " in " << why.dump();
  // Every genuine frame a node was offered is accepted or was never seen (DDS lost it); the
  // forged ones are all refused: accepted = genuine - unseen exactly.
  long offered_total = 0;
  for (const nlohmann::json& n : attacked.report["nodes"]) {
    const nlohmann::json& s = n["summary"];
    long peers_sent = 0;
    for (const nlohmann::json& m : attacked.report["nodes"])
      if (m["id"] != n["id"]) peers_sent += m["summary"]["sent_frames"].get<long>();
    const nlohmann::json& a = s["accounting"];
    const long accepted = a["received"].get<long>() - a["rejected"].get<long>();
    EXPECT_EQ(accepted + a["unseen"].get<long>(), peers_sent) << "node " << n["id"] << ": " << a.dump();
    EXPECT_GE(accepted, peers_sent * 95 / 100) << "node " << n["id"];
    EXPECT_EQ(s["sweeps"].get<int>(), kFrames);
    EXPECT_EQ(s["pinned_senders"].get<int>(), 2);
    EXPECT_TRUE(a["balanced"].get<bool>()) << a.dump();
    offered_total += a["received"].get<long>();
  }
  EXPECT_GT(offered_total, 1000) << "the forgeries reached the nodes";
  const double fused_clean = clean.report["totals"]["fused_per_sweep"].get<double>();
  const double fused_attacked = totals["fused_per_sweep"].get<double>();
  std::printf("fused per sweep: clean %.3f, attacked %.3f\n", fused_clean, fused_attacked);
  EXPECT_GE(fused_attacked, 0.95 * fused_clean);
  EXPECT_LE(totals["deadline_miss_rate"].get<double>(), clean.report["totals"]["deadline_miss_rate"].get<double>() + 0.05)
      << "clean " << clean.report["totals"]["deadline_miss_rate"] << ", attacked " << totals["deadline_miss_rate"];
}

TEST(AttackSuiteTest, UnderDdsSecurityTheOutsiderChangesNothing) {
  const AttackedRun attacked = RunFleet("s", "all", true);
  ASSERT_TRUE(attacked.report.is_object()) << attacked.fleet;
  std::printf("%s", attacked.attacker.c_str());
  EXPECT_NE(attacked.attacker.find("(heard 0 senders)"), std::string::npos) << "it cannot read the fleet: " << attacked.attacker;
  EXPECT_GT(Sent(attacked.attacker, "prestart"), 100) << attacked.attacker;
  const nlohmann::json& totals = attacked.report["totals"];
  EXPECT_EQ(totals["accounting"]["rejected"].get<long>(), 0) << "no forged sample reached a node: " << totals["rejected"].dump();
  for (const nlohmann::json& n : attacked.report["nodes"]) {
    const nlohmann::json& a = n["summary"]["accounting"];
    EXPECT_EQ(a["received"].get<long>() + a["unseen"].get<long>(), 2 * kFrames) << "node " << n["id"] << ": " << a.dump();
    EXPECT_EQ(n["summary"]["sweeps"].get<int>(), kFrames);
  }
}

}  // namespace
