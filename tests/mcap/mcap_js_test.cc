// A reader no one here wrote: Foxglove's @mcap/core (installed by deploy/install.sh into
// tests/mcap/js/) reads files of v2v's MCAP writer, linearly with every CRC checked and through
// the summary's indexes, and finds what v2v's own reader finds; a flipped bit inside a chunk
// makes it fail too (the CRCs are the ones it checks); a fleet's recordings hold one message per
// channel and sweep, valid against Foxglove's JSON schemas (@foxglove/schemas).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mcap/mcap_reader.h"
#include "tests/mcap/sample_recording.h"

namespace v2v::mcap {
namespace {

struct NodeRun {
  int code = -1;
  std::string out;
};

NodeRun ReadWithMcapCore(const std::string& path) {
  const std::string cmd = "node " V2V_SOURCE_DIR "/tests/mcap/js/read_mcap.mjs " + path + " 2>&1";
  NodeRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(McapJsTest, FoxglovesReaderFindsWhatOursFinds) {
  for (Compression c : {Compression::kZstd, Compression::kNone}) {
    const std::string path = ::testing::TempDir() + "v2v_mcap_js_" + std::to_string(::getpid()) + ".mcap";
    WriterOptions o;
    o.compression = c;
    o.chunk_bytes = 16 << 10;
    WriteSample(path, o, 500);
    auto ours = ReadMcap(path);
    ASSERT_TRUE(ours.ok()) << ours.status().message();
    const NodeRun r = ReadWithMcapCore(path);
    ASSERT_EQ(r.code, 0) << "node tests/mcap/js/read_mcap.mjs (npm packages from deploy/install.sh):\n" << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["library"], "v2v");
    ASSERT_EQ(j["schemas"].size(), ours->schemas.size());
    for (const auto& s : j["schemas"]) EXPECT_EQ(s["encoding"], ours->schemas.at(s["id"].get<uint16_t>()).encoding);
    ASSERT_EQ(j["channels"].size(), ours->channels.size());
    for (const auto& ch : j["channels"]) {
      const Channel& mine = ours->channels.at(ch["id"].get<uint16_t>());
      EXPECT_EQ(ch["topic"], mine.topic);
      EXPECT_EQ(ch["schema_id"], mine.schema_id);
      EXPECT_EQ(ch["message_encoding"], mine.message_encoding);
      EXPECT_EQ(ch["metadata"].size(), mine.metadata.size());
    }
    uint64_t bytes = 0, sum = 0;
    std::map<std::string, uint64_t> per_channel;
    for (const Message& m : ours->messages) {
      bytes += m.data.size();
      for (unsigned char b : m.data) sum += b;
      ++per_channel[std::to_string(m.channel_id)];
    }
    for (const char* how : {"stream", "indexed"}) {
      EXPECT_EQ(j[how]["messages"], ours->messages.size()) << how;
      EXPECT_EQ(j[how]["bytes"], bytes) << how;
      EXPECT_EQ(j[how]["sum"], sum) << how;
      for (const auto& [ch, n] : per_channel) EXPECT_EQ(j[how]["per_channel"][ch], n) << how << " channel " << ch;
    }
    EXPECT_EQ(j["statistics"]["message_count"], ours->statistics.message_count);
    EXPECT_EQ(j["statistics"]["chunk_count"], ours->chunks);
    EXPECT_EQ(j["chunks"], ours->chunks) << "one chunk index per chunk";
    EXPECT_EQ(j["indexed_channels"], ours->channels.size());

    // A flipped bit in the middle of the file (inside a chunk): Foxglove's reader refuses it too.
    std::ifstream in(path, std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    b[b.size() / 3] = static_cast<char>(b[b.size() / 3] ^ 0x10);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
    EXPECT_FALSE(ReadMcap(path).ok());
    const NodeRun flipped = ReadWithMcapCore(path);
    EXPECT_EQ(flipped.code, 1) << flipped.out;
    EXPECT_NE(flipped.out.find("\"error\""), std::string::npos) << flipped.out;
    std::remove(path.c_str());
  }
}

// `v2v fleet --record DIR`: each vehicle's run as an MCAP file that Foxglove's reader opens,
// one status, scene update, transform and fused frame per sweep the vehicle reported, every
// scene update and transform valid against Foxglove's own JSON schemas; `v2v score --mcap`
// rescores the recordings to the fleet's online score.
TEST(McapJsTest, AFleetRecordingOpensInFoxglovesReaderWithValidSceneMessages) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(::testing::TempDir()) / ("v2v_mcap_fleet_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::string cmd = std::string(V2V_BINARY) + " fleet --method nofusion --sdvs 3 --frames 12 --time-scale 0.5 --startup 10 "
                          "--record " + (d / "rec").string() + " --out " + (d / "out").string() + " --topic-suffix _mcap" +
                          std::to_string(::getpid()) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << out;
  int files = 0;
  for (const auto& e : fs::directory_iterator(d / "out")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("node_", 0) != 0 || e.path().extension() != ".jsonl") continue;
    const std::string id = name.substr(5, name.size() - 11);
    // The vehicle's own count of sweeps (its summary line).
    std::ifstream metrics(e.path());
    std::string line, summary;
    while (std::getline(metrics, line))
      if (line.find("\"summary\"") != std::string::npos) summary = line;
    ASSERT_FALSE(summary.empty()) << name;
    const int sweeps = nlohmann::json::parse(summary)["sweeps"];
    EXPECT_GE(sweeps, 10) << "vehicle " << id;
    const std::string file = (d / "rec" / ("vehicle_" + id + ".mcap")).string();
    auto ours = ReadMcap(file);
    ASSERT_TRUE(ours.ok()) << ours.status().message();
    EXPECT_FALSE(ours->truncated) << ours->truncation;
    EXPECT_EQ(ours->messages.size(), static_cast<size_t>(4 * sweeps + 1)) << "the run, then 4 per sweep";
    const NodeRun r = ReadWithMcapCore(file);
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* topic : {"status", "objects", "tf", "detections"})
      EXPECT_EQ(j["topics"]["/vehicle_" + id + "/" + topic], sweeps) << "vehicle " << id << " " << topic;
    EXPECT_EQ(j["foxglove"]["invalid"], 0) << j["foxglove"]["first_error"];
    EXPECT_EQ(j["foxglove"]["valid"], 2 * sweeps);
    EXPECT_EQ(j["indexed"]["messages"], 4 * sweeps + 1);
    ++files;
  }
  EXPECT_EQ(files, 3);

  // Rescored offline from the recordings: the fleet's online score, where the online scorer
  // missed no frame (it listens best effort; the recordings hold every frame).
  std::vector<std::string> recordings;
  for (const auto& e : fs::directory_iterator(d / "rec")) recordings.push_back(e.path().string());
  std::string files_arg;
  for (const std::string& f : recordings) files_arg += " " + f;
  auto v2v = [](const std::string& args) {
    FILE* q = popen((std::string(V2V_BINARY) + " " + args + " 2>&1").c_str(), "r");
    std::string text;
    char b[4096];
    size_t k;
    while ((k = fread(b, 1, sizeof(b), q)) > 0) text.append(b, k);
    const int st = pclose(q);
    return std::make_pair(WIFEXITED(st) ? WEXITSTATUS(st) : -1, text);
  };
  const auto [code, text] = v2v("score --mcap" + files_arg + " --json " + (d / "offline.json").string());
  ASSERT_EQ(code, 0) << text;
  EXPECT_NE(text.find("recorded score (3 recordings"), std::string::npos) << text;
  std::ifstream report_in(d / "out" / "report.json"), offline_in(d / "offline.json");
  const nlohmann::json online = nlohmann::json::parse(report_in)["accuracy"], offline = nlohmann::json::parse(offline_in);
  EXPECT_EQ(offline["frames_missing"], 0);
  std::printf("online: %s frames scored, %s missing, AP@0.7 %s; from the recordings: %s frames, AP@0.7 %s\n",
              online["frames_scored"].dump().c_str(), online["frames_missing"].dump().c_str(), online["ap70"].dump().c_str(),
              offline["frames_scored"].dump().c_str(), offline["ap70"].dump().c_str());
  if (online["frames_missing"] == 0) {
    EXPECT_EQ(offline["frames_scored"], online["frames_scored"]);
    for (const char* k : {"ap50", "ap70", "num_detections", "num_ground_truth", "l2_1s", "l2_2s", "l2_3s", "tcr_percent"})
      EXPECT_EQ(offline[k], online[k]) << k << "\n" << offline.dump() << "\n" << online.dump();
  } else {
    EXPECT_GT(offline["frames_scored"].get<int>(), online["frames_scored"].get<int>());
  }
  // A cut recording is scored with a warning (its whole chunks); a flipped bit is an error.
  {
    std::ifstream in(recordings[0], std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::ofstream(d / "cut.mcap", std::ios::binary) << b.substr(0, b.size() / 2);
    b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 4);
    std::ofstream(d / "flipped.mcap", std::ios::binary) << b;
  }
  const auto cut = v2v("score --mcap " + (d / "cut.mcap").string());
  EXPECT_EQ(cut.first, 0) << cut.second;
  EXPECT_NE(cut.second.find("truncated at byte"), std::string::npos) << cut.second;
  const auto flipped = v2v("score --mcap " + (d / "flipped.mcap").string());
  EXPECT_EQ(flipped.first, 1) << flipped.second;
  EXPECT_NE(flipped.second.find("flipped.mcap: mcap: malformed"), std::string::npos) << flipped.second;
  EXPECT_EQ(flipped.second.find("terminate"), std::string::npos) << flipped.second;
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::mcap
