// `v2v bench transport`: one-way latency and loss of FeatureFrames between two processes,
// for both vendors and several frame sizes at 10 Hz, through our Transport and through the
// raw vendor path in the same run (overhead = our median / raw median); `v2v bench security`:
// plain vs DDS Security. Each run is a runtime/bench/transport_probe.h probe.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
#include "cli/host_json.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/stats.h"
#include "runtime/bench/transport_probe.h"
#include "runtime/transport/transport.h"

namespace v2v::cli {
namespace {

struct PeerArgs {
  std::string dds = "cyclone";
  bool raw = false;
  std::string topic;
  int frames = 50;
  std::string out;
  std::string pki;  // DDS Security (bench security)
};

runtime::ProbeOptions ProbeOf(const PeerArgs& a) {
  auto vendor = runtime::ParseVendor(a.dds);
  Check(vendor.status());
  runtime::ProbeOptions o;
  o.vendor = *vendor;
  o.raw = a.raw;
  o.topic = a.topic;
  o.frames = a.frames;
  o.pki = a.pki;
  return o;
}

// The probe's peer: this binary's hidden `bench transport-peer`.
runtime::ProbeResult Probe(const std::string& self, runtime::Vendor v, bool raw, size_t size, int frames, const std::string& topic,
                           const std::string& pki) {
  runtime::ProbeOptions o;
  o.vendor = v, o.raw = raw, o.bytes = size, o.frames = frames, o.topic = topic, o.pki = pki;
  auto r = runtime::RunTransportProbe(o, [&self](const runtime::ProbeOptions& p, const std::string& out) {
    std::vector<std::string> args = {self, "bench", "transport-peer", "--dds", runtime::VendorName(p.vendor), p.raw ? "--raw" : "--ours",
                                     "--topic", p.topic, "--frames", std::to_string(p.frames), "--out", out};
    if (!p.pki.empty()) args.insert(args.end(), {"--pki", p.pki});
    return args;
  });
  Check(r.status());
  return *std::move(r);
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
  const std::string self = SelfExe();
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
        const runtime::ProbeResult run = Probe(self, v, raw, size, a.frames, topic, "");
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
          const runtime::ProbeResult run = Probe(self, v, false, size, a.frames, topic, secure ? a.pki : "");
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
    cmd->callback([a] { Check(runtime::RunProbeReader(ProbeOf(*a), a->out)); });
  }
}

}  // namespace v2v::cli
