#include "vehicle/recorded_run.h"

#include <nlohmann/json.hpp>

#include "mcap/mcap_reader.h"
#include "runtime/record/detection_json.h"

namespace v2v::vehicle {

StatusOr<RecordedRun> ReadRecordedRun(const std::vector<std::string>& files) {
  if (files.empty()) return InvalidArgumentError("score: no recordings given");
  RecordedRun run;
  std::string run_key;  // what every file must agree on
  for (const std::string& path : files) {
    StatusOr<mcap::McapFile> f = mcap::ReadMcap(path);
    if (!f.ok()) return Status(f.status().code(), path + ": " + f.status().message());
    if (f->truncated) run.warnings.push_back(path + ": " + f->truncation + " (its whole chunks are scored)");
    bool have_run = false;
    for (const mcap::Message& m : f->messages) {
      const std::string& topic = f->channels.at(m.channel_id).topic;
      if (topic == "/run") {
        const nlohmann::json j = nlohmann::json::parse(m.data, nullptr, false);
        if (j.is_discarded() || !j.is_object() || !j.contains("seed") || !j.contains("fleet") || !j.contains("first_frame") ||
            !j.contains("frames"))
          return DataLossError(path + ": the /run message lacks seed, fleet, first_frame or frames");
        try {
          const std::string key = nlohmann::json{{"seed", j["seed"]}, {"fleet", j["fleet"]}, {"first_frame", j["first_frame"]},
                                                 {"frames", j["frames"]}, {"config", j.value("config", "")},
                                                 {"sync_triggers", j.value("sync_triggers", false)}}
                                      .dump();
          if (!run_key.empty() && key != run_key) return InvalidArgumentError(path + ": a recording of another run (" + key + " vs " + run_key + ")");
          run_key = key;
          run.seed = j["seed"].get<uint64_t>();
          run.fleet = j["fleet"].get<std::vector<uint32_t>>();
          run.first_frame = j["first_frame"].get<int>();
          run.num_frames = j["frames"].get<int>();
          run.config_path = j.value("config", "");
          run.sync_triggers = j.value("sync_triggers", false);
        } catch (const nlohmann::json::exception& e) {
          return DataLossError(path + ": the /run message has a field of the wrong type: " + e.what());
        }
        have_run = true;
      } else if (topic.size() > 11 && topic.compare(topic.size() - 11, 11, "/detections") == 0) {
        StatusOr<runtime::DetectionFrame> d = runtime::DetectionFrameFromJson(m.data);
        if (!d.ok()) return Status(d.status().code(), path + ": " + d.status().message());
        run.frames.emplace(FrameKey{d->header.sender_id, d->header.seq}, std::move(*d));
      }
    }
    if (!have_run) return DataLossError(path + ": no /run message (not a v2v node recording)");
  }
  return run;
}

}  // namespace v2v::vehicle
