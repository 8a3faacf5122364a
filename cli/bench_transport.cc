// `v2v bench transport`: one-way latency and loss of FeatureFrames between two processes,
// for both vendors and several frame sizes at 10 Hz, through our Transport and through the
// raw vendor path in the same run (overhead = our median / raw median).
#include <signal.h>
#include <sys/wait.h>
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
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "runtime/sim_clock.h"
#include "runtime/transport/raw_path.h"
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

Endpoint Open(runtime::Vendor v, bool raw, bool writer, const std::string& topic) {
  Endpoint e;
  if (raw) {
    auto r = runtime::CreateRawFeaturePath(v, writer, topic, BenchQos());
    Check(r.status());
    e.raw = std::move(*r);
    return e;
  }
  auto t = runtime::CreateTransport(v);
  Check(t.status());
  e.transport = std::move(*t);
  if (writer) {
    auto w = e.transport->CreateWriter(runtime::TopicKind::kFeatureFrame, topic, BenchQos());
    Check(w.status());
    e.writer = std::move(*w);
  } else {
    auto r = e.transport->CreateReader(runtime::TopicKind::kFeatureFrame, topic, BenchQos());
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
};

// The receiving process: records (seq, one-way latency) per frame.
void RunPeer(const PeerArgs& a) {
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  Endpoint e = Open(*vendor, a.raw, false, a.topic);
  std::ofstream out(a.out);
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
    for (auto& [seq, sent] : seen) {
      out << seq << " " << (wall - sent) << "\n";
      ++got;
      any = true;
      last = std::chrono::steady_clock::now();
    }
  }
}

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

struct BenchArgs {
  int frames = 50;
  std::string sizes = "30000,300000,1000000,3000000";
  std::string out = "bench_transport.json";
};

void RunBenchTransport(const BenchArgs& a) {
  std::vector<size_t> sizes;
  std::stringstream ss(a.sizes);
  for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(static_cast<size_t>(std::stoul(tok)));
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw CommandError("cannot find the v2v binary");
  self[n] = '\0';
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
        const std::string file = "/tmp/v2v_bench_" + std::to_string(::getpid()) + ".txt";
        const pid_t pid = fork();
        if (pid == 0) {
          execl(self, self, "bench", "transport-peer", "--dds", runtime::VendorName(v), raw ? "--raw" : "--ours",
                "--topic", topic.c_str(), "--frames", std::to_string(a.frames).c_str(), "--out", file.c_str(),
                static_cast<char*>(nullptr));
          _exit(127);
        }
        Endpoint w = Open(v, raw, true, topic);
        for (int i = 0; i < 500 && w.Matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        std::this_thread::sleep_for(std::chrono::milliseconds(700));  // let discovery settle (see transport_test)
        runtime::FeatureFrame f;
        f.bitstream.resize(size);
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < a.frames; ++i) {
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
        int status = 0;
        waitpid(pid, &status, 0);
        std::ifstream in(file);
        std::vector<double> lat;
        uint64_t seq;
        int64_t ns;
        while (in >> seq >> ns) lat.push_back(static_cast<double>(ns) * 1e-6);
        std::remove(file.c_str());
        const double median = Pct(lat, 0.5), p99 = Pct(lat, 0.99);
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
  nlohmann::json j{{"frames_per_run", a.frames}, {"rate_hz", 10}, {"qos", "best effort, keep last 64"}, {"results", results}};
  Check(WriteFileAtomically(a.out, j.dump(2) + "\n"));
  std::printf("wrote %s\n", a.out.c_str());
}

}  // namespace

void AddBenchTransportCommands(CLI::App* bench) {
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
    cmd->callback([a] { RunPeer(*a); });
  }
}

}  // namespace v2v::cli
