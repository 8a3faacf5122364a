#include "runtime/fleet/fleet_launcher.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/host_cpu_json.h"
#include "core/stats.h"
#include "runtime/node/vehicle_node.h"
#include "runtime/sim_clock.h"

namespace v2v::runtime {
namespace {

std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // Child: die with the launcher, log to a file, become the node.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() == 1) _exit(127);
  FILE* log = std::fopen(log_path.c_str(), "w");
  if (log) {
    dup2(fileno(log), 1);
    dup2(fileno(log), 2);
  }
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "exec %s failed: %s\n", argv[0], std::strerror(errno));
  _exit(127);
}

// A clock running ahead by d sees sim time t at wall time epoch + t - d: its epoch is earlier.
int64_t SkewNs(const FleetOptions& o, size_t index) {
  double ms = 0;
  for (const auto& [i, d] : o.clock_skew_ms)
    if (i == index) ms += d;
  return static_cast<int64_t>(ms * 1e6 / o.time_scale);
}

}  // namespace

std::string Ros2ObjectsTopic(const std::string& topic_suffix, uint32_t id) {
  std::string ns = "/v2v";
  for (char c : topic_suffix) ns += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return ns + "/vehicle_" + std::to_string(id) + "/perception/object_recognition/objects";
}

StatusOr<FleetReport> RunFleet(const FleetOptions& o, const std::atomic<bool>* interrupt,
                               const std::function<void(const FleetProgress&)>& progress) {
  namespace fs = std::filesystem;
  if (o.sdvs.empty()) return InvalidArgumentError("fleet: no SDVs");
  if (!o.node_command) return InvalidArgumentError("fleet: no node_command");
  if (o.sweep_period_ns <= 0) return InvalidArgumentError("fleet: the sweep period must be > 0");
  if (o.dds != "cyclone" && o.dds != "fastdds" && o.dds != "mixed")
    return InvalidArgumentError("fleet: --dds must be cyclone, fastdds or mixed");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return IoError("fleet: cannot create " + o.out_dir + ": " + ec.message());

  const int64_t epoch = SimClock::WallNowNs() + static_cast<int64_t>(o.startup_s * 1e9) -
                        static_cast<int64_t>(static_cast<double>(o.first_frame * o.sweep_period_ns) / o.time_scale);

  // Each node names its writers here and accepts its peers' ids from those only (writer_registry.h);
  // an earlier run's files would name writers that no longer exist.
  const std::string registry = (fs::path(o.out_dir) / "writers").string();
  fs::remove_all(registry, ec);
  if (ec) return IoError("fleet: cannot clear " + registry + ": " + ec.message());

  FleetReport report;
  for (size_t i = 0; i < o.sdvs.size(); ++i) {
    const uint32_t id = o.sdvs[i];
    const std::string vendor = o.dds == "mixed" ? (i % 2 ? "fastdds" : "cyclone") : o.dds;
    NodeLaunch launch;
    launch.id = id;
    launch.index = i;
    launch.fleet = o.sdvs;
    launch.vendor = vendor;
    launch.epoch_unix_ns = epoch - SkewNs(o, i);
    launch.metrics_path = (fs::path(o.out_dir) / ("node_" + std::to_string(id) + ".jsonl")).string();
    launch.writer_registry_dir = registry;
    if (!o.record_dir.empty()) launch.mcap_path = (fs::path(o.record_dir) / ("vehicle_" + std::to_string(id) + ".mcap")).string();
    if (o.ros2_objects) launch.ros2_objects_topic = Ros2ObjectsTopic(o.topic_suffix, id);
    std::vector<std::string> args;
    if (!o.netns_prefix.empty()) args = {"ip", "netns", "exec", o.netns_prefix + std::to_string(i)};
    const std::vector<std::string> command = o.node_command(launch);
    if (command.empty()) return InvalidArgumentError("fleet: no command for node " + std::to_string(id));
    args.insert(args.end(), command.begin(), command.end());
    NodeResult r;
    r.id = id;
    r.pid = Spawn(args, (fs::path(o.out_dir) / ("node_" + std::to_string(id) + ".log")).string());
    if (r.pid < 0) return InternalError("fleet: fork failed");
    report.nodes.push_back(r);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const double run_s = o.startup_s + (o.num_frames * static_cast<double>(o.sweep_period_ns) * 1e-9 + 0.5) / o.time_scale;
  double stalled_s = 0;
  for (const auto& st : o.stalls) stalled_s += st.for_s;
  const double timeout_s = run_s + 20.0 + stalled_s;
  std::vector<bool> done(report.nodes.size(), false), kill_done(o.kill_after.size(), false);
  std::vector<int> stall_state(o.stalls.size(), 0);  // 0 pending, 1 stopped, 2 resumed
  bool terminating = false;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::vector<std::string> metrics;
  for (const NodeResult& r : report.nodes) metrics.push_back((fs::path(o.out_dir) / ("node_" + std::to_string(r.id) + ".jsonl")).string());
  FleetProgressTracker tracker(metrics, static_cast<uint64_t>(o.sdvs.size()) * static_cast<uint64_t>(std::max(0, o.num_frames)),
                               static_cast<double>(NodeOptions().miss_tolerance_ns) * 1e-6);
  double next_progress_s = 1.0;
  while (std::count(done.begin(), done.end(), false) > 0) {
    if (progress && elapsed() >= next_progress_s) {
      progress(tracker.Poll(elapsed()));
      next_progress_s = elapsed() + 1.0;
    }
    for (size_t k = 0; k < o.kill_after.size(); ++k) {
      const auto [idx, at] = o.kill_after[k];
      if (!kill_done[k] && idx < report.nodes.size() && elapsed() >= at) {
        kill_done[k] = true;
        if (!done[idx]) {
          ::kill(report.nodes[idx].pid, SIGKILL);
          report.nodes[idx].killed_by_launcher = true;
        }
      }
    }
    for (size_t k = 0; k < o.stalls.size(); ++k) {
      const auto& st = o.stalls[k];
      if (st.index >= report.nodes.size() || done[st.index]) continue;
      if (stall_state[k] == 0 && elapsed() >= st.at_s) {
        ::kill(report.nodes[st.index].pid, SIGSTOP);
        report.nodes[st.index].stalled_by_launcher = true;
        stall_state[k] = 1;
      } else if (stall_state[k] == 1 && (elapsed() >= st.at_s + st.for_s || terminating)) {
        ::kill(report.nodes[st.index].pid, SIGCONT);
        stall_state[k] = 2;
      }
    }
    if (!terminating && ((interrupt && interrupt->load()) || elapsed() > timeout_s)) {
      terminating = true;
      for (size_t i = 0; i < report.nodes.size(); ++i)
        if (!done[i]) ::kill(report.nodes[i].pid, SIGTERM);
    }
    if (terminating && elapsed() > timeout_s + 5.0) {
      for (size_t i = 0; i < report.nodes.size(); ++i)
        if (!done[i]) ::kill(report.nodes[i].pid, SIGKILL);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (size_t i = 0; i < report.nodes.size(); ++i) {
        if (report.nodes[i].pid != pid) continue;
        done[i] = true;
        if (WIFEXITED(status)) report.nodes[i].exit_code = WEXITSTATUS(status);
        if (WIFSIGNALED(status)) report.nodes[i].term_signal = WTERMSIG(status);
      }
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  // Aggregate.
  nlohmann::json nodes = nlohmann::json::array();
  std::vector<double> latency, delta_t, cpu_per_sweep, e2e;
  uint64_t sent_bytes = 0, fused = 0, sweeps = 0, misses = 0;
  std::map<std::string, uint64_t> rejected, link_drops, fuse_rejected;
  std::map<std::string, double> stage_ms;  // summed over nodes
  // Where every received sample ended, summed over nodes (SampleAccounting's fields).
  std::map<std::string, uint64_t> accounting;
  bool balanced = true;
  report.all_ok = true;
  std::ostringstream table;
  table << "| node | pid | exit | sweeps | sent KB | fused/sweep | rejected | link drops | deadline misses | CPU ms/sweep |\n"
           "|---|---|---|---|---|---|---|---|---|---|\n";
  for (NodeResult& r : report.nodes) {
    r.summary_json = LastLine((fs::path(o.out_dir) / ("node_" + std::to_string(r.id) + ".jsonl")).string());
    nlohmann::json s = nlohmann::json::parse(r.summary_json, nullptr, false);
    const bool has_summary = !s.is_discarded() && s.is_object() && s.value("type", "") == "summary";
    const bool ok = r.exit_code == 0 && has_summary;
    report.all_ok = report.all_ok && ok;
    nlohmann::json n{{"id", r.id}, {"pid", r.pid}, {"exit_code", r.exit_code}, {"signal", r.term_signal},
                     {"killed_by_launcher", r.killed_by_launcher}, {"stalled_by_launcher", r.stalled_by_launcher}, {"ok", ok}};
    std::string status = r.term_signal ? std::string("signal ") + strsignal(r.term_signal) : std::to_string(r.exit_code);
    if (r.stalled_by_launcher) status += " (stalled)";
    if (has_summary) {
      n["summary"] = s;
      for (double v : s["arrival_latency_ms"]) latency.push_back(v);
      for (double v : s["delta_t_ms"]) delta_t.push_back(v);
      if (s.contains("e2e_latency_ms"))
        for (double v : s["e2e_latency_ms"]) e2e.push_back(v);
      sent_bytes += s["sent_bytes"].get<uint64_t>();
      fused += s["fused_frames"].get<uint64_t>();
      sweeps += s["sweeps"].get<uint64_t>();
      misses += s["deadline_misses"].get<uint64_t>();
      uint64_t rej = 0, drops = 0;
      for (auto it = s["rejected"].begin(); it != s["rejected"].end(); ++it) rejected[it.key()] += it->get<uint64_t>(), rej += it->get<uint64_t>();
      for (auto it = s["link_drops"].begin(); it != s["link_drops"].end(); ++it) link_drops[it.key()] += it->get<uint64_t>(), drops += it->get<uint64_t>();
      if (s.contains("stage_cpu_ms"))
        for (auto it = s["stage_cpu_ms"].begin(); it != s["stage_cpu_ms"].end(); ++it) stage_ms[it.key()] += it->get<double>();
      if (s.contains("accounting") && s["accounting"].is_object()) {
        // Every counter of the node's accounting (NodeSummaryToJson names them), summed.
        for (auto it = s["accounting"].begin(); it != s["accounting"].end(); ++it)
          if (it->is_number_unsigned()) accounting[it.key()] += it->get<uint64_t>();
        balanced = balanced && s["accounting"].value("balanced", false);
      } else {
        balanced = false;
      }
      if (s.contains("fuse_rejected"))
        for (auto it = s["fuse_rejected"].begin(); it != s["fuse_rejected"].end(); ++it) fuse_rejected[it.key()] += it->get<uint64_t>();
      const auto& cpu = s["cpu_ms"];
      const double cpu_total = cpu["publish"].get<double>() + cpu["receive"].get<double>() + cpu["fuse"].get<double>();
      const double n_sweeps = std::max(1.0, s["sweeps"].get<double>());
      cpu_per_sweep.push_back(cpu_total / n_sweeps);
      char line[256];
      std::snprintf(line, sizeof(line), "| %u | %d | %s | %llu | %.0f | %.2f | %llu | %llu | %llu | %.2f |\n", r.id, r.pid,
                    status.c_str(), static_cast<unsigned long long>(s["sweeps"].get<uint64_t>()),
                    s["sent_bytes"].get<uint64_t>() / 1024.0,
                    s["sweeps"].get<uint64_t>() ? s["fused_frames"].get<double>() / s["sweeps"].get<double>() : 0.0,
                    static_cast<unsigned long long>(rej), static_cast<unsigned long long>(drops),
                    static_cast<unsigned long long>(s["deadline_misses"].get<uint64_t>()), cpu_total / n_sweeps);
      table << line;
    } else {
      table << "| " << r.id << " | " << r.pid << " | " << status << (r.killed_by_launcher ? " (killed by launcher)" : "")
            << " | - | - | - | - | - | - | - |\n";
    }
    nodes.push_back(n);
  }
  const double sim_seconds = o.num_frames * static_cast<double>(o.sweep_period_ns) * 1e-9;
  nlohmann::json j;
  j["seed"] = o.seed;
  j["sdvs"] = o.sdvs;
  j["frames"] = o.num_frames;
  j["time_scale"] = o.time_scale;
  j["dds"] = o.dds;
  j["link"] = o.link;
  j["method"] = o.method;
  j["host"] = HostCpuJson(DescribeHostCpu());  // the CPU the timings below ran on
  if (o.method == "synthetic") j["payload_bytes"] = o.payload_bytes;
  j["nodes"] = nodes;
  j["totals"] = {{"sweeps", sweeps},
                 {"fused_per_sweep", sweeps ? static_cast<double>(fused) / static_cast<double>(sweeps) : 0.0},
                 {"bytes_on_air_per_s", sim_seconds > 0 ? static_cast<double>(sent_bytes) / sim_seconds : 0.0},
                 {"arrival_latency_ms", {{"p50", Quantile(latency, 0.5)}, {"p99", Quantile(latency, 0.99)}}},
                 {"delta_t_ms", {{"min", Quantile(delta_t, 0.0)}, {"p50", Quantile(delta_t, 0.5)}, {"max", Quantile(delta_t, 1.0)}}},
                 {"sweep_end_to_detections_ms", {{"p50", Quantile(e2e, 0.5)}, {"p99", Quantile(e2e, 0.99)}}},
                 {"rejected", rejected},
                 {"link_drops", link_drops},
                 {"fuse_rejected", fuse_rejected},
                 {"deadline_misses", misses},
                 {"deadline_miss_rate", sweeps ? static_cast<double>(misses) / (2.0 * static_cast<double>(sweeps)) : 0.0},
                 {"cpu_ms_per_sweep_per_node", {{"mean", cpu_per_sweep.empty() ? 0.0 : std::accumulate(cpu_per_sweep.begin(), cpu_per_sweep.end(), 0.0) / static_cast<double>(cpu_per_sweep.size())},
                                                {"max", Quantile(cpu_per_sweep, 1.0)}}},
                 {"accounting", accounting},
                 {"accounting_balanced", balanced},
                 {"all_ok", report.all_ok}};
  // Whether the run kept up with its clock: fewer than 1 % of the events late.
  const double miss_rate = j["totals"]["deadline_miss_rate"].get<double>();
  j["totals"]["time_scale_held"] = miss_rate < 0.01;
  j["totals"]["real_time_held"] = o.time_scale >= 1.0 && miss_rate < 0.01;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, ms] : stage_ms) stages[name] = sweeps ? ms / static_cast<double>(sweeps) : 0.0;
  j["totals"]["stage_cpu_ms_per_sweep"] = stages;
  report.json = j.dump(2);
  char tail[512];
  std::snprintf(tail, sizeof(tail),
                "fused frames per sweep %.2f | bytes on air %.2f Mbit/s | arrival latency p50 %.1f ms p99 %.1f ms | "
                "dt p50 %.1f ms | sweep end to detections p50 %.1f ms p99 %.1f ms | deadline misses %llu\n",
                j["totals"]["fused_per_sweep"].get<double>(), j["totals"]["bytes_on_air_per_s"].get<double>() * 8e-6,
                Quantile(latency, 0.5), Quantile(latency, 0.99), Quantile(delta_t, 0.5), Quantile(e2e, 0.5),
                Quantile(e2e, 0.99), static_cast<unsigned long long>(misses));
  table << tail;
  {
    char held[160];
    std::snprintf(held, sizeof(held), "time scale %.2f %s (%.2f %% of events late)%s\n", o.time_scale,
                  miss_rate < 0.01 ? "held" : "NOT held", 100 * miss_rate,
                  o.time_scale >= 1.0 ? "" : " — slow motion; real time not attempted");
    table << held;
  }
  {
    auto n = [&](const char* k) { return static_cast<unsigned long long>(accounting[k]); };
    char acc[640];
    std::snprintf(acc, sizeof(acc),
                  "samples received %llu = %llu rejected + %llu dropped by the link + %llu in the link at the end + %llu delivered; "
                  "delivered = %llu dropped by the window + %llu replaced by newer + %llu fused + %llu held at the end; "
                  "%llu fused but unusable; DDS lost %llu, refused %llu; %llu numbered by their senders but never seen; %s\n",
                  n("received"), n("rejected"), n("link_dropped"), n("in_link_at_end"), n("delivered"), n("window_dropped"),
                  n("replaced"), n("fused"), n("held_at_end"), n("fused_unused"), n("dds_lost"), n("dds_rejected"), n("unseen"),
                  balanced ? "every node's samples add up" : "NOT balanced on every node");
    table << acc;
  }
  if (!stage_ms.empty()) {
    table << "CPU ms per sweep per node by stage:";
    for (const auto& [name, ms] : stage_ms) {
      char b[64];
      std::snprintf(b, sizeof(b), " %s %.1f", name.c_str(), sweeps ? ms / static_cast<double>(sweeps) : 0.0);
      table << b;
    }
    table << "\n";
  }
  report.table = table.str();
  std::ofstream(fs::path(o.out_dir) / "report.json") << report.json << "\n";
  return report;
}

}  // namespace v2v::runtime
