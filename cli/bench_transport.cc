// `v2v bench transport`: one-way latency and loss of FeatureFrames between two processes,
// for both vendors and several frame sizes at 10 Hz, through our Transport and through the
// raw vendor path in the same run (overhead = our median / raw median).
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/stats.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/raw_path.h"
#include "runtime/transport/security.h"
#include "runtime/transport/transport.h"

namespace v2v::cli {
namespace {

using runtime::SimClock;

runtime::QosProfile BenchQos() {
  runtime::QosProfile q = runtime::SensorStreamQos();
  q.deadline_ns = 0;
  q.history_depth = 64;
  q.max_samples = 256;
  return q;
}

// Abstracts "ours" vs "raw" for the writer and reader sides.
struct Endpoint {
  std::unique_ptr<runtime::Transport> transport;
  std::unique_ptr<runtime::Writer> writer;
  std::unique_ptr<runtime::Reader> reader;
  std::unique_ptr<runtime::RawFeaturePath> raw;

  int Matched() { return raw ? raw->Matched() : (writer ? writer->GetStatus().matched : reader->GetStatus().matched); }
};

// `pki` non-empty: DDS Security, the writer as vehicle_0 (partition sdv_0), the reader as
// vehicle_1 (partition sdv_*), as in a secure fleet.
Endpoint Open(runtime::Vendor v, bool raw, bool writer, const std::string& topic, const std::string& pki = "") {
  Endpoint e;
  if (raw) {
    auto r = runtime::CreateRawFeaturePath(v, writer, topic, BenchQos());
    Check(r.status());
    e.raw = std::move(*r);
    return e;
  }
  runtime::TransportOptions options;
  runtime::QosProfile qos = BenchQos();
  if (!pki.empty()) {
    auto files = runtime::FleetPkiIdentity(pki, writer ? "vehicle_0" : "vehicle_1");
    Check(files.status());
    options.security = *files;
    qos.partition = writer ? runtime::VehiclePartition(0) : runtime::kAnyVehiclePartition;
  }
  auto t = runtime::CreateTransport(v, options);
  Check(t.status());
  e.transport = std::move(*t);
  if (writer) {
    auto w = e.transport->CreateWriter(runtime::TopicKind::kFeatureFrame, topic, qos);
    Check(w.status());
    e.writer = std::move(*w);
  } else {
    auto r = e.transport->CreateReader(runtime::TopicKind::kFeatureFrame, topic, qos);
    Check(r.status());
    e.reader = std::move(*r);
  }
  return e;
}

struct PeerArgs {
  std::string dds = "cyclone";
  bool raw = false;
  std::string topic;
  int frames = 50;
  std::string out;
  std::string pki;  // DDS Security (bench security)
};

double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// The receiving process: records (seq, one-way latency) per frame, then the process CPU
// spent from the first frame to the last ("cpu MS FRAMES").
void RunPeer(const PeerArgs& a) {
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  Endpoint e = Open(*vendor, a.raw, false, a.topic, a.pki);
  std::ofstream out(a.out);
  double cpu_first = 0, cpu_last = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  int got = 0;
  bool any = false;
  while (got < a.frames) {
    const auto now = std::chrono::steady_clock::now();
    if (now - start > std::chrono::seconds(60) || (any && now - last > std::chrono::seconds(3))) break;
    std::vector<std::pair<uint64_t, int64_t>> seen;
    if (e.raw) {
      e.raw->WaitForData(5'000'000);
      e.raw->Take(&seen);
    } else {
      e.reader->WaitForData(5'000'000);
      std::vector<runtime::Received> r;
      if (e.reader->Take(&r, 64).ok())
        for (auto& s : r) {
          const auto& f = std::get<runtime::FeatureFrame>(s.message);
          seen.emplace_back(f.header.seq, f.header.sweep_start_ns);
        }
    }
    const int64_t wall = SimClock::WallNowNs();
    if (!seen.empty()) {
      cpu_last = ProcessCpuMs();
      if (!any) cpu_first = cpu_last;
    }
    for (auto& [seq, sent] : seen) {
      out << seq << " " << (wall - sent) << "\n";
      ++got;
      any = true;
      last = std::chrono::steady_clock::now();
    }
  }
  out << "cpu " << (cpu_last - cpu_first) << " " << got << "\n";
}

struct RunResult {
  std::vector<double> latency_ms;  // one-way, per received frame
  double writer_cpu_ms = 0;        // writer process CPU while publishing
  double reader_cpu_ms = 0;        // reader process CPU from its first frame to its last
  int reader_frames = 0;
};

// One writer (this process) -> one reader (a forked `v2v bench transport-peer`) run at 10 Hz.
RunResult RunOnce(const char* self, runtime::Vendor v, bool raw, size_t size, int frames, const std::string& topic,
                  const std::string& pki) {
  const std::string file = "/tmp/v2v_bench_" + std::to_string(::getpid()) + ".txt";
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> args = {self, "bench", "transport-peer", "--dds", runtime::VendorName(v), raw ? "--raw" : "--ours",
                                     "--topic", topic, "--frames", std::to_string(frames), "--out", file};
    if (!pki.empty()) args.insert(args.end(), {"--pki", pki});
    std::vector<char*> argv;
    for (std::string& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(self, argv.data());
    _exit(127);
  }
  RunResult r;
  {
    Endpoint w = Open(v, raw, true, topic, pki);
    for (int i = 0; i < 500 && w.Matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(700));  // let discovery settle (see transport_test)
    runtime::FeatureFrame f;
    f.bitstream.resize(size);
    const double cpu0 = ProcessCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; ++i) {
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(100 * i));
      const int64_t now = SimClock::WallNowNs();
      if (raw) {
        Check(w.raw->Publish(static_cast<uint64_t>(i), now, size));
      } else {
        f.header.seq = static_cast<uint64_t>(i);
        f.header.sweep_start_ns = now;
        Check(w.writer->Publish(f));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last frame's fragments leave
    r.writer_cpu_ms = ProcessCpuMs() - cpu0;
    int status = 0;
    waitpid(pid, &status, 0);
  }
  std::ifstream in(file);
  for (std::string word; in >> word;) {
    if (word == "cpu") {
      in >> r.reader_cpu_ms >> r.reader_frames;
      break;
    }
    int64_t ns = 0;
    in >> ns;
    r.latency_ms.push_back(static_cast<double>(ns) * 1e-6);
  }
  std::remove(file.c_str());
  return r;
}

struct BenchArgs {
  int frames = 50;
  std::string sizes = "30000,300000,1000000,3000000";
  std::string out = "bench_transport.json";
};

std::vector<size_t> ParseSizes(const std::string& text) {
  std::vector<size_t> sizes;
  std::stringstream ss(text);
  try {
    for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(static_cast<size_t>(std::stoul(tok)));
  } catch (...) {
    throw CommandError("--sizes expects comma-separated byte counts, got '" + text + "'");
  }
  for (size_t s : sizes)
    if (s == 0 || s > (4u << 20)) throw CommandError("--sizes: each size must be 1..4194304 bytes");
  return sizes;
}

std::string SelfExe() {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw CommandError("cannot find the v2v binary");
  self[n] = '\0';
  return self;
}

void RunBenchTransport(const BenchArgs& a) {
  const std::vector<size_t> sizes = ParseSizes(a.sizes);
  const std::string self_path = SelfExe();
  const char* self = self_path.c_str();
  nlohmann::json results = nlohmann::json::array();
  ProgressBar bar("transport runs", static_cast<int>(sizes.size() * 4));
  int done = 0;
  std::printf("| vendor | frame | path | median ms | p99 ms | loss | overhead (median ours/raw) |\n|---|---|---|---|---|---|---|\n");
  for (runtime::Vendor v : {runtime::Vendor::kCyclone, runtime::Vendor::kFastDds}) {
    for (size_t size : sizes) {
      double raw_median = 0;
      for (bool raw : {true, false}) {
        const std::string topic = "bench_" + std::to_string(::getpid()) + "_" + runtime::VendorName(v) + "_" +
                                  std::to_string(size) + (raw ? "_raw" : "_ours");
        const RunResult run = RunOnce(self, v, raw, size, a.frames, topic, "");
        const std::vector<double>& lat = run.latency_ms;
        const double median = Quantile(lat, 0.5), p99 = Quantile(lat, 0.99);
        const double loss = 1.0 - static_cast<double>(lat.size()) / a.frames;
        if (raw) raw_median = median;
        const double ratio = !raw && raw_median > 0 ? median / raw_median : 1.0;
        results.push_back({{"vendor", runtime::VendorName(v)}, {"bytes", size}, {"path", raw ? "raw" : "ours"},
                           {"frames", a.frames}, {"received", lat.size()}, {"median_ms", median}, {"p99_ms", p99},
                           {"loss", loss}, {"overhead_ratio", raw ? nlohmann::json(nullptr) : nlohmann::json(ratio)}});
        char ratio_text[32] = "";
        if (!raw) std::snprintf(ratio_text, sizeof(ratio_text), "%.2f", ratio);
        std::printf("| %s | %zu KB | %s | %.2f | %.2f | %.1f %% | %s |\n", runtime::VendorName(v), size / 1000,
                    raw ? "raw vendor" : "v2v Transport", median, p99, 100 * loss, ratio_text);
        std::fflush(stdout);
        bar.Update(++done);
      }
    }
  }
  bar.Finish();
  nlohmann::json j{{"host", HostJson()}, {"frames_per_run", a.frames}, {"rate_hz", 10}, {"qos", "best effort, keep last 64"}, {"results", results}};
  Check(WriteFileAtomically(a.out, j.dump(2) + "\n"));
  std::printf("wrote %s\n", a.out.c_str());
}

struct SecurityBenchArgs {
  int frames = 100;
  int repeats = 3;
  std::string sizes = "30000,300000";
  std::string pki = "/tmp/v2v_bench_pki";
  std::string out = "bench_security.json";
};

// Plain vs DDS Security (the fleet's governance: discovery and liveliness encrypted, data
// AES-GCM encrypted, read/write access control), same sizes, same process, both vendors.
void RunBenchSecurity(const SecurityBenchArgs& a) {
  const std::vector<size_t> sizes = ParseSizes(a.sizes);
  const std::string self = SelfExe();
  const std::string script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
  if (std::system(("bash '" + script + "' '" + a.pki + "' 2 >/dev/null").c_str()) != 0)
    throw CommandError("cannot make the fleet PKI with " + script);
  nlohmann::json results = nlohmann::json::array();
  ProgressBar bar("security runs", static_cast<int>(sizes.size() * 4) * a.repeats);
  int done = 0;
  std::printf("| vendor | frame | mode | median ms | p99 ms | loss | writer CPU ms/frame | reader CPU ms/frame | "
              "latency ratio | CPU ratio |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (runtime::Vendor v : {runtime::Vendor::kCyclone, runtime::Vendor::kFastDds}) {
    for (size_t size : sizes) {
      // Plain and secure runs alternate, so drift of the host affects both alike; latency
      // percentiles pool every frame, CPU per frame is the median over repeats.
      struct Mode {
        std::vector<double> latency, writer_cpu, reader_cpu;
        int sent = 0;
      } modes[2];
      for (int rep = 0; rep < a.repeats; ++rep) {
        for (int secure = 0; secure < 2; ++secure) {
          // v2v_features*: the topics the fleet's permissions cover.
          const std::string topic = "v2v_features_bench_" + std::to_string(::getpid()) + "_" + runtime::VendorName(v) +
                                    "_" + std::to_string(size) + "_" + std::to_string(rep) + (secure ? "_secure" : "_plain");
          const RunResult run = RunOnce(self.c_str(), v, false, size, a.frames, topic, secure ? a.pki : "");
          Mode& m = modes[secure];
          m.latency.insert(m.latency.end(), run.latency_ms.begin(), run.latency_ms.end());
          m.sent += a.frames;
          m.writer_cpu.push_back(run.writer_cpu_ms / a.frames);
          m.reader_cpu.push_back(run.reader_frames > 1 ? run.reader_cpu_ms / (run.reader_frames - 1) : 0.0);
          bar.Update(++done);
        }
      }
      double plain_median = 0, plain_cpu = 0;
      for (int secure = 0; secure < 2; ++secure) {
        const Mode& m = modes[secure];
        const double median = Quantile(m.latency, 0.5), p99 = Quantile(m.latency, 0.99);
        const double loss = 1.0 - static_cast<double>(m.latency.size()) / m.sent;
        const double wcpu = Quantile(m.writer_cpu, 0.5), rcpu = Quantile(m.reader_cpu, 0.5);
        const double cpu = wcpu + rcpu;
        if (!secure) plain_median = median, plain_cpu = cpu;
        const double lat_ratio = secure && plain_median > 0 ? median / plain_median : 1.0;
        const double cpu_ratio = secure && plain_cpu > 0 ? cpu / plain_cpu : 1.0;
        results.push_back({{"vendor", runtime::VendorName(v)}, {"bytes", size}, {"mode", secure ? "secure" : "plain"},
                           {"frames", m.sent}, {"received", m.latency.size()}, {"median_ms", median},
                           {"p99_ms", p99}, {"loss", loss}, {"writer_cpu_ms_per_frame", wcpu},
                           {"reader_cpu_ms_per_frame", rcpu}, {"writer_cpu_ms_per_frame_runs", m.writer_cpu},
                           {"reader_cpu_ms_per_frame_runs", m.reader_cpu},
                           {"latency_ratio", secure ? nlohmann::json(lat_ratio) : nlohmann::json(nullptr)},
                           {"cpu_ratio", secure ? nlohmann::json(cpu_ratio) : nlohmann::json(nullptr)}});
        char lr[32] = "", cr[32] = "";
        if (secure) std::snprintf(lr, sizeof lr, "%.2f", lat_ratio), std::snprintf(cr, sizeof cr, "%.2f", cpu_ratio);
        std::printf("| %s | %zu KB | %s | %.2f | %.2f | %.1f %% | %.3f | %.3f | %s | %s |\n", runtime::VendorName(v),
                    size / 1000, secure ? "DDS Security" : "plain", median, p99, 100 * loss, wcpu, rcpu, lr, cr);
        std::fflush(stdout);
      }
    }
  }
  bar.Finish();
  nlohmann::json j{{"host", HostJson()}, {"frames_per_run", a.frames},
                   {"repeats", a.repeats},
                   {"rate_hz", 10},
                   {"qos", "best effort, keep last 64"},
                   {"governance", "discovery+liveliness ENCRYPT, data ENCRYPT (AES-GCM), rtps NONE, read/write access control"},
                   {"cpu", "process CPU (all DDS threads): writer while publishing, reader from its first frame to its last"},
                   {"results", results}};
  Check(WriteFileAtomically(a.out, j.dump(2) + "\n"));
  std::printf("wrote %s\n", a.out.c_str());
}

}  // namespace

void AddBenchTransportCommands(CLI::App* bench) {
  {
    auto* cmd = bench->add_subcommand("security", "DDS Security vs plain: one-way latency and CPU, both vendors (ratios)");
    auto a = std::make_shared<SecurityBenchArgs>();
    cmd->add_option("--frames", a->frames, "frames per run (10 Hz)")->capture_default_str()->check(CLI::Range(5, 10000));
    cmd->add_option("--sizes", a->sizes, "comma-separated frame sizes in bytes")->capture_default_str();
    cmd->add_option("--repeats", a->repeats, "alternating plain/secure runs per vendor and size")->capture_default_str()->check(CLI::Range(1, 100));
    cmd->add_option("--pki", a->pki, "fleet PKI directory (made if missing)")->capture_default_str();
    cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
    cmd->callback([a] { RunBenchSecurity(*a); });
  }
  {
    auto* cmd = bench->add_subcommand("transport", "one-way latency and loss between two processes, ours vs raw vendor");
    auto a = std::make_shared<BenchArgs>();
    cmd->add_option("--frames", a->frames, "frames per run (10 Hz)")->capture_default_str()->check(CLI::Range(5, 10000));
    cmd->add_option("--sizes", a->sizes, "comma-separated frame sizes in bytes")->capture_default_str();
    cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
    cmd->callback([a] { RunBenchTransport(*a); });
  }
  {
    auto* cmd = bench->add_subcommand("transport-peer", "(internal) the receiving side of bench transport");
    cmd->group("");
    auto a = std::make_shared<PeerArgs>();
    cmd->add_option("--dds", a->dds)->required();
    cmd->add_flag("--raw,!--ours", a->raw);
    cmd->add_option("--topic", a->topic)->required();
    cmd->add_option("--frames", a->frames);
    cmd->add_option("--out", a->out)->required();
    cmd->add_option("--pki", a->pki);
    cmd->callback([a] { RunPeer(*a); });
  }
}

}  // namespace v2v::cli
