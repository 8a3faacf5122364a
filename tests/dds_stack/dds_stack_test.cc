// Integration into DDS stacks: programs written against idl/v2v_messages.idl only (one per
// vendor, tests/dds_stack/idl_listener_*.c*) read the DetectionFrames of a running fleet of
// real vehicles, using only the published XML configs (deploy/dds/).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <regex>
#include <string>
#include <thread>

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
