// A reader no one here wrote: Foxglove's @mcap/core (installed by deploy/install.sh into
// tests/mcap/js/) reads files of v2v's MCAP writer, linearly with every CRC checked and through
// the summary's indexes, and finds what v2v's own reader finds; a flipped bit inside a chunk
// makes it fail too (the CRCs are the ones it checks); a fleet's recordings hold one message per
// channel and sweep, valid against Foxglove's JSON schemas (@foxglove/schemas), and their DDS
// samples decode with Foxglove's omgidl reader; replayed, they feed a fresh node.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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
  const std::string suffix = "_mcap" + std::to_string(::getpid());
  const std::string cmd = std::string(V2V_BINARY) + " fleet --method v2vnet+codec --sdvs 3 --frames 12 --time-scale 0.5 --startup 10 --link ideal "
                          "--record " + (d / "rec").string() + " --out " + (d / "out").string() + " --topic-suffix " + suffix +
                          " 2>&1";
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
    const nlohmann::json sj = nlohmann::json::parse(summary);
    const int sweeps = sj["sweeps"];
    EXPECT_GE(sweeps, 10) << "vehicle " << id;
    const int sent = sj["sent_frames"], received = sj["received_samples"];
    EXPECT_EQ(sent, sweeps);
    const std::string file = (d / "rec" / ("vehicle_" + id + ".mcap")).string();
    auto ours = ReadMcap(file);
    ASSERT_TRUE(ours.ok()) << ours.status().message();
    EXPECT_FALSE(ours->truncated) << ours->truncation;
    // The run, 4 JSON messages per sweep, and the DDS samples: a FeatureFrame and the fused
    // DetectionFrame sent per sweep, and every sample received.
    // (plus the sweep's points and ground truth: 6 JSON messages per sweep.)
    EXPECT_EQ(ours->messages.size(), static_cast<size_t>(6 * sweeps + 1 + sent + sweeps + received));
    const NodeRun r = ReadWithMcapCore(file);
    ASSERT_EQ(r.code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* topic : {"status", "objects", "tf", "detections", "points", "ground_truth"})
      EXPECT_EQ(j["topics"]["/vehicle_" + id + "/" + topic], sweeps) << "vehicle " << id << " " << topic;
    EXPECT_EQ(j["foxglove"]["invalid"], 0) << j["foxglove"]["first_error"];
    EXPECT_EQ(j["foxglove"]["valid"], 4 * sweeps) << "scene updates of objects and truth, transforms, point clouds";
    EXPECT_EQ(j["indexed"]["messages"], 6 * sweeps + 1 + sent + sweeps + received);
    // Every DDS sample decodes with Foxglove's IDL parser and CDR reader from the recorded IDL:
    // the sent frames are this vehicle's, as many and as large as its summary says.
    EXPECT_EQ(j["cdr"]["failed"], 0) << j["cdr"]["first_error"];
    const nlohmann::json& cdr = j["cdr"]["per_topic"];
    const std::string dds = "/vehicle_" + id + "/dds/";
    ASSERT_TRUE(cdr.contains(dds + "sent/v2v_features" + suffix)) << cdr.dump();
    EXPECT_EQ(cdr[dds + "sent/v2v_features" + suffix]["messages"], sent);
    EXPECT_EQ(cdr[dds + "sent/v2v_features" + suffix]["payload_bytes"], sj["sent_bytes"]);
    EXPECT_EQ(cdr[dds + "sent/v2v_features" + suffix]["senders"], nlohmann::json::array({std::stoi(id)}));
    EXPECT_EQ(cdr[dds + "sent/v2v_detections" + suffix]["messages"], sweeps);
    ASSERT_TRUE(cdr.contains(dds + "received/v2v_features" + suffix)) << cdr.dump();
    EXPECT_EQ(cdr[dds + "received/v2v_features" + suffix]["messages"], received);
    EXPECT_EQ(cdr[dds + "received/v2v_features" + suffix]["senders"].size(), 2u);
    EXPECT_EQ(cdr[dds + "received/v2v_features" + suffix]["payload_bytes"], sj["received_bytes"]);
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
  // A run paired against itself: every (vehicle, frame) in both, every difference exactly 0, a tie.
  const auto [self_code, self_text] =
      v2v("score --mcap" + files_arg + " --against" + files_arg + " --bootstrap 200 --json " + (d / "paired.json").string());
  ASSERT_EQ(self_code, 0) << self_text;
  std::ifstream paired_in(d / "paired.json");
  const nlohmann::json paired = nlohmann::json::parse(paired_in)["paired"];
  EXPECT_EQ(paired["frames"], offline["frames_scored"]) << paired.dump();
  ASSERT_FALSE(paired["differences"].empty()) << paired.dump();
  for (const auto& [metric, d_metric] : paired["differences"].items()) {
    EXPECT_EQ(d_metric["observed"].get<double>(), 0.0) << metric;
    EXPECT_EQ(d_metric["ci95"][0].get<double>(), 0.0) << metric;
    EXPECT_EQ(d_metric["ci95"][1].get<double>(), 0.0) << metric;
    EXPECT_FALSE(d_metric["separated"].get<bool>()) << metric;
  }
  EXPECT_NE(self_text.find("(a tie)"), std::string::npos) << self_text;
  // Replayed onto DDS: the other vehicles' recorded frames reach a fresh node for the first
  // vehicle (the same scenario and options), which fuses them as that vehicle did in the fleet —
  // the same bytes in the same window give the same detections, where they arrive in time.
  {
    auto first = ReadMcap(recordings[0]);
    ASSERT_TRUE(first.ok());
    const nlohmann::json run = nlohmann::json::parse(first->messages[0].data);
    const uint32_t receiver = run["fleet"][0];
    std::string fleet;
    for (const auto& v : run["fleet"]) fleet += (fleet.empty() ? "" : ",") + std::to_string(v.get<uint32_t>());
    const long long epoch = static_cast<long long>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count() +
        25'000'000'000LL);  // the fresh node loads three networks first: on a loaded CI host that can take 15 s
    const std::string replay_cmd = std::string(V2V_BINARY) + " replay" + files_arg + " --exclude " + std::to_string(receiver) +
                                   " --epoch-ns " + std::to_string(epoch) + " --time-scale 0.5 2>&1";
    FILE* replay = popen(replay_cmd.c_str(), "r");
    const auto fresh = v2v("node --seed " + run["seed"].dump() + " --id " + std::to_string(receiver) + " --fleet " + fleet +
                           " --first-frame " + run["first_frame"].dump() + " --frames " + run["frames"].dump() +
                           " --method " + run["method"].get<std::string>() + " --link ideal --time-scale 0.5 --epoch-ns " +
                           std::to_string(epoch) + " --topic-suffix " + suffix + " --mcap " + (d / "fresh.mcap").string());
    std::string replay_out;
    while ((n = fread(buf, 1, sizeof(buf), replay)) > 0) replay_out.append(buf, n);
    ASSERT_EQ(pclose(replay), 0) << replay_out;
    ASSERT_EQ(fresh.first, 0) << fresh.second;
    const size_t report_at = replay_out.rfind("\n{");  // its report, the last line
    ASSERT_NE(report_at, std::string::npos) << replay_out;
    const nlohmann::json rj = nlohmann::json::parse(replay_out.substr(report_at + 1));
    EXPECT_EQ(rj["undecodable"], 0);
    EXPECT_EQ(rj["publish_errors"], 0);
    EXPECT_EQ(rj["published"], rj["samples"]);
    EXPECT_GT(rj["per_topic"]["v2v_features" + suffix].get<int>(), 0) << rj.dump();
    // The fused frames, sweep by sweep, against the recorded ones of the same vehicle.
    auto topic_messages = [](const McapFile& f, const std::string& topic) {
      std::vector<std::string> data;
      for (const Message& m : f.messages)
        if (f.channels.at(m.channel_id).topic == topic) data.push_back(m.data);
      return data;
    };
    auto again = ReadMcap((d / "fresh.mcap").string());
    ASSERT_TRUE(again.ok()) << again.status().message();
    auto recorded = ReadMcap((d / "rec" / ("vehicle_" + std::to_string(receiver) + ".mcap")).string());
    ASSERT_TRUE(recorded.ok());
    const std::string ns = "/vehicle_" + std::to_string(receiver) + "/";
    const auto then = topic_messages(*recorded, ns + "detections"), now = topic_messages(*again, ns + "detections");
    const auto then_status = topic_messages(*recorded, ns + "status"), now_status = topic_messages(*again, ns + "status");
    ASSERT_EQ(now.size(), then.size());
    // Where the fresh node fused the same frames as the vehicle did (the same senders at the
    // same Δt), its detections must be byte-identical. Which frames those are depends on time:
    // a frame is in the window if it was taken before the deadline, and the recorded senders
    // published when their own (possibly late) perception finished, so a receiver that is more
    // or less late than the original fuses other frames. Measured on an idle host: 12 of 12
    // sweeps the same frames, all identical; on a host with a busy core, 1-3 of 12.
    int same_inputs = 0, same = 0, fused_now = 0, fused_then = 0;
    for (size_t k = 0; k < now.size(); ++k) {
      const nlohmann::json a = nlohmann::json::parse(now_status[k]), b = nlohmann::json::parse(then_status[k]);
      fused_now += a["fused"].get<int>();
      fused_then += b["fused"].get<int>();
      if (a["senders"] != b["senders"] || a["delta_t_ms"] != b["delta_t_ms"]) continue;
      ++same_inputs;
      same += now[k] == then[k];
      EXPECT_EQ(now[k], then[k]) << "sweep " << k << ": the same inputs fused to other detections";
    }
    const size_t summary_at = fresh.second.rfind("{\"accounting\"");
    const std::string fresh_summary = summary_at == std::string::npos ? fresh.second : fresh.second.substr(summary_at);
    std::printf("replay: %s samples published, max lateness %s ms, %s readers at the start; fresh node fused %d frames "
                "(fleet: %d); %d of %zu sweeps fused the same frames, %d of them to identical detections\nfresh node: %s\n",
                rj["published"].dump().c_str(), rj["max_lateness_ms"].dump().c_str(), rj["readers_at_start"].dump().c_str(),
                fused_now, fused_then, same_inputs, now.size(), same, fresh_summary.substr(0, 600).c_str());
    EXPECT_GE(rj["readers_at_start"].get<int>(), 1) << "the fresh node was not up when the replay began";
    EXPECT_GT(fused_now, 0);
    // It took the replayed frames (all but those after its last sweep).
    EXPECT_GE(nlohmann::json::parse(fresh_summary.substr(0, fresh_summary.find('\n')))["received_samples"].get<int>(),
              rj["per_topic"]["v2v_features" + suffix].get<int>() / 2);
  }
  // A cut recording is scored and replayed with a warning (its whole chunks); a flipped bit is
  // an error to both.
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
  const auto cut_replay = v2v("replay --dry-run " + (d / "cut.mcap").string());
  EXPECT_EQ(cut_replay.first, 0) << cut_replay.second;
  EXPECT_NE(cut_replay.second.find("truncated at byte"), std::string::npos) << cut_replay.second;
  const auto flipped_replay = v2v("replay --dry-run " + (d / "flipped.mcap").string());
  EXPECT_EQ(flipped_replay.first, 1) << flipped_replay.second;
  EXPECT_NE(flipped_replay.second.find("flipped.mcap: mcap: malformed"), std::string::npos) << flipped_replay.second;
  fs::remove_all(d);
}

}  // namespace
}  // namespace v2v::mcap
