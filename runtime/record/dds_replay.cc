#include "runtime/record/dds_replay.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "mcap/mcap_reader.h"
#include "runtime/node/sweep_processor.h"
#include "runtime/qos.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/cdr.h"

namespace v2v::runtime {
namespace {

// The v2v kind an omgidl schema names, if any.
std::optional<TopicKind> KindOfSchema(const mcap::Schema& s) {
  if (s.encoding != "omgidl") return std::nullopt;
  for (TopicKind k : {TopicKind::kFeatureFrame, TopicKind::kLidarFrame, TopicKind::kDetectionFrame, TopicKind::kFleetControl})
    if (s.name == V2vIdlTypeName(k)) return k;
  return std::nullopt;
}

std::optional<uint32_t> ParseVehicle(const std::string& s) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return static_cast<uint32_t>(std::stoul(s));
}

// The recorded topic with its v2v base name kept and the suffix replaced.
std::string Retopic(const std::string& recorded, const std::string& suffix) {
  std::string best;
  for (const char* base : {DefaultTopicName(TopicKind::kFeatureFrame), DefaultTopicName(TopicKind::kLidarFrame),
                           DefaultTopicName(TopicKind::kDetectionFrame), DefaultTopicName(TopicKind::kFleetControl),
                           kSharedOutputsTopic}) {
    const std::string b = base;
    if (recorded.compare(0, b.size(), b) == 0 && b.size() > best.size()) best = b;
  }
  return best.empty() ? recorded : best + suffix;
}

}  // namespace

StatusOr<ReplayLoad> LoadReplay(const std::vector<std::string>& files, const ReplaySelection& sel) {
  if (sel.direction != "sent" && sel.direction != "received")
    return InvalidArgumentError("replay: direction must be sent or received, not '" + sel.direction + "'");
  ReplayLoad load;
  for (const std::string& path : files) {
    StatusOr<mcap::McapFile> file = mcap::ReadMcap(path);
    if (!file.ok()) return Status(file.status().code(), path + ": " + file.status().message());
    if (file->truncated) load.warnings.push_back(path + ": " + file->truncation + " (replaying its whole chunks)");
    // channel id -> (kind, vehicle, topic), for the selected direction's v2v CDR channels
    struct Selected {
      TopicKind kind;
      uint32_t vehicle;
      std::string topic;
    };
    std::map<uint16_t, Selected> channels;
    for (const auto& [id, ch] : file->channels) {
      auto dir = ch.metadata.find("direction");
      if (ch.message_encoding != "cdr" || dir == ch.metadata.end() || dir->second != sel.direction) continue;
      auto schema = file->schemas.find(ch.schema_id);
      const std::optional<TopicKind> kind = schema == file->schemas.end() ? std::nullopt : KindOfSchema(schema->second);
      auto topic = ch.metadata.find("dds_topic");
      auto vehicle_text = ch.metadata.find("vehicle");
      const std::optional<uint32_t> vehicle =
          vehicle_text == ch.metadata.end() ? std::nullopt : ParseVehicle(vehicle_text->second);
      if (!kind || topic == ch.metadata.end() || topic->second.empty() || !vehicle) {
        load.warnings.push_back(path + ": channel " + ch.topic + " is not a v2v CDR channel (no v2v omgidl schema, "
                                "dds_topic or vehicle); left out");
        continue;
      }
      if (sel.exclude.count(*vehicle)) continue;
      channels[id] = {*kind, *vehicle, sel.retopic ? Retopic(topic->second, sel.topic_suffix) : topic->second};
    }
    for (mcap::Message& m : file->messages) {
      auto c = channels.find(m.channel_id);
      if (c == channels.end()) continue;
      StatusOr<AnyMessage> decoded =
          DecodeCdr(c->second.kind, reinterpret_cast<const uint8_t*>(m.data.data()), m.data.size());
      if (!decoded.ok()) {
        ++load.undecodable;
        continue;
      }
      load.samples.push_back({m.log_time, c->second.vehicle, c->second.topic, std::move(*decoded)});
    }
  }
  std::stable_sort(load.samples.begin(), load.samples.end(),
                   [](const ReplaySample& a, const ReplaySample& b) { return a.log_time_ns < b.log_time_ns; });
  return load;
}

StatusOr<ReplayReport> ReplayOntoDds(const std::vector<ReplaySample>& samples, const ReplayOptions& o,
                                     const std::atomic<bool>* stop, const std::function<void(uint64_t)>& progress) {
  if (!(o.time_scale > 0) || !std::isfinite(o.time_scale)) return InvalidArgumentError("replay: time scale must be > 0");
  V2V_ASSIGN_OR_RETURN(std::unique_ptr<Transport> transport, CreateTransport(o.vendor, o.transport));
  // One writer per vehicle and topic, as in the recorded fleet: a receiver binds each sender id
  // to its own writer and budgets each writer's rate (runtime/node/sender_bindings.h).
  std::map<std::pair<uint32_t, std::string>, std::unique_ptr<Writer>> writers;
  for (const ReplaySample& s : samples) {
    auto& w = writers[{s.vehicle, s.dds_topic}];
    if (!w) {
      V2V_ASSIGN_OR_RETURN(w, transport->CreateWriter(KindOf(s.message), s.dds_topic, SensorStreamQos()));
    }
  }
  const SimClock clock(o.epoch_unix_ns, o.time_scale);
  ReplayReport r;
  for (const ReplaySample& s : samples) {
    // Short sleeps, so that a stop is heard within 50 ms.
    for (;;) {
      if (stop && stop->load()) break;
      const int64_t wait = clock.WallFromSim(static_cast<int64_t>(s.log_time_ns)) - SimClock::WallNowNs();
      if (wait <= 0) break;
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(wait, 50'000'000)));
    }
    if (stop && stop->load()) {
      r.stopped = true;
      break;
    }
    const double lateness_ms =
        static_cast<double>(SimClock::WallNowNs() - clock.WallFromSim(static_cast<int64_t>(s.log_time_ns))) * 1e-6;
    if (lateness_ms > 20) ++r.late;
    r.max_lateness_ms = std::max(r.max_lateness_ms, lateness_ms);
    Writer& w = *writers[{s.vehicle, s.dds_topic}];
    if (r.published + r.publish_errors == 0) r.readers_at_start = w.GetStatus().matched;
    // A topic's type is fixed by its first sample; a later one of another type is an error, counted.
    const Status st = w.Publish(s.message);
    if (st.ok()) {
      ++r.published;
      ++r.per_topic[s.dds_topic];
    } else {
      ++r.publish_errors;
    }
    if (progress) progress(r.published);
  }
  // Best-effort samples still in flight die with the writer.
  if (!r.stopped) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return r;
}

std::string ReplayReportToJson(const ReplayLoad& load, const ReplayReport& r) {
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [t, n] : r.per_topic) topics[t] = n;
  nlohmann::json j{{"type", "replay"}, {"samples", load.samples.size()}, {"undecodable", load.undecodable},
                   {"published", r.published}, {"publish_errors", r.publish_errors}, {"late", r.late},
                   {"max_lateness_ms", r.max_lateness_ms}, {"readers_at_start", r.readers_at_start}, {"stopped", r.stopped}, {"per_topic", topics},
                   {"warnings", load.warnings}};
  return j.dump();
}

int64_t ReplayEpochNs(const ReplayLoad& load, int64_t epoch_ns, double start_in_s, double time_scale, int64_t now_ns) {
  if (epoch_ns != 0 || load.samples.empty()) return epoch_ns != 0 ? epoch_ns : now_ns;
  const double first_s = static_cast<double>(load.samples.front().log_time_ns) * 1e-9 / time_scale;
  return now_ns + static_cast<int64_t>((start_in_s - first_s) * 1e9);
}

double ReplaySpanS(const ReplayLoad& load, double time_scale) {
  if (load.samples.empty()) return 0;
  return static_cast<double>(load.samples.back().log_time_ns - load.samples.front().log_time_ns) * 1e-9 / time_scale;
}

ReplayReport PlanReplay(const ReplayLoad& load) {
  ReplayReport plan;
  for (const ReplaySample& s : load.samples) ++plan.per_topic[s.dds_topic];
  return plan;
}

}  // namespace v2v::runtime
