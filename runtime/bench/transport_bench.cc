#include "runtime/bench/transport_bench.h"

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "core/number_list.h"
#include "core/setting_json.h"
#include "core/stats.h"

namespace v2v::runtime {
namespace {

using nlohmann::json;

std::string Fmt(const char* f, double v) {
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

StatusOr<ProbeResult> Probe(const TransportBenchOptions& o, const ProbePeerCommand& peer, Vendor v, bool raw, size_t size,
                            const std::string& topic, const std::string& pki) {
  ProbeOptions p;
  p.vendor = v, p.raw = raw, p.bytes = size, p.frames = o.frames, p.topic = topic, p.pki = pki;
  return RunTransportProbe(p, peer);
}

}  // namespace

StatusOr<std::vector<size_t>> ParseFrameSizes(const std::string& text) {
  auto values = ParseUnsignedList(text, 4u << 20, /*skip_empty=*/false);
  if (!values.ok()) return InvalidArgumentError("--sizes expects comma-separated byte counts up to 4194304: " + values.status().message());
  std::vector<size_t> sizes;
  for (uint64_t v : *values) {
    if (v == 0) return InvalidArgumentError("--sizes: each size must be 1..4194304 bytes");
    sizes.push_back(static_cast<size_t>(v));
  }
  return sizes;
}

StatusOr<BenchReport> BenchTransport(const TransportBenchOptions& o, const ProbePeerCommand& peer,
                                              const std::function<void(int, int)>& progress) {
  json results = json::array();
  std::string t = "| vendor | frame | path | median ms | p99 ms | loss | overhead (median ours/raw) |\n|---|---|---|---|---|---|---|\n";
  const int total = static_cast<int>(o.sizes.size() * 4);
  int done = 0;
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    for (size_t size : o.sizes) {
      double raw_median = 0;
      for (bool raw : {true, false}) {
        const std::string topic = o.topic_prefix + "_" + VendorName(v) + "_" + std::to_string(size) + (raw ? "_raw" : "_ours");
        V2V_ASSIGN_OR_RETURN(const ProbeResult run, Probe(o, peer, v, raw, size, topic, ""));
        const std::vector<double>& lat = run.latency_ms;
        const double median = Quantile(lat, 0.5), p99 = Quantile(lat, 0.99);
        const double loss = 1.0 - static_cast<double>(lat.size()) / o.frames;
        if (raw) raw_median = median;
        const double ratio = !raw && raw_median > 0 ? median / raw_median : 1.0;
        results.push_back({{"vendor", VendorName(v)}, {"bytes", size}, {"path", raw ? "raw" : "ours"}, {"frames", o.frames},
                           {"received", lat.size()}, {"median_ms", median}, {"p99_ms", p99}, {"loss", loss},
                           {"overhead_ratio", raw ? json(nullptr) : json(ratio)}});
        char row[256];
        std::snprintf(row, sizeof row, "| %s | %zu KB | %s | %.2f | %.2f | %.1f %% | %s |\n", VendorName(v), size / 1000,
                      raw ? "raw vendor" : "v2v Transport", median, p99, 100 * loss, raw ? "" : Fmt("%.2f", ratio).c_str());
        t += row;
        if (progress) progress(++done, total);
      }
    }
  }
  TransportBenchOptions settings_of = o;  // the settings bind mutable fields
  const json j{{"frames_per_run", o.frames}, {"rate_hz", 10}, {"qos", "best effort, keep last 64"}, {"results", results},
               {"options", SettingsToJson(TransportBenchSettings(settings_of, false))}};
  return BenchReport{j.dump(2), t};
}

std::vector<Setting> TransportBenchSettings(TransportBenchOptions& o, bool security) {
  std::vector<Setting> s = {Setting("frames", "--frames", "frames per run (10 Hz)", &o.frames).Range(5, 10000)};
  if (!security) return s;
  s.push_back(Setting("repeats", "--repeats", "alternating plain/secure runs per vendor and size", &o.repeats).Range(1, 100));
  s.push_back(Setting("pki", "--pki", "fleet PKI directory (made if missing)", &o.pki));
  return s;
}

StatusOr<BenchReport> BenchSecurity(const TransportBenchOptions& o, const ProbePeerCommand& peer,
                                             const std::function<void(int, int)>& progress) {
  // Two vehicles' identities (the probe's writer and reader) in the fleet's PKI layout.
  if (!o.pki_script.empty() && std::system(("bash '" + o.pki_script + "' '" + o.pki + "' 2 >/dev/null").c_str()) != 0)
    return FailedPreconditionError("cannot make the fleet PKI with " + o.pki_script);
  json results = json::array();
  std::string t = "| vendor | frame | mode | median ms | p99 ms | loss | writer CPU ms/frame | reader CPU ms/frame | "
                  "latency ratio | CPU ratio |\n|---|---|---|---|---|---|---|---|---|---|\n";
  const int total = static_cast<int>(o.sizes.size() * 4) * o.repeats;
  int done = 0;
  for (Vendor v : {Vendor::kCyclone, Vendor::kFastDds}) {
    for (size_t size : o.sizes) {
      // Plain and secure runs alternate, so drift of the host affects both alike; latency
      // percentiles pool every frame, CPU per frame is the median over repeats.
      struct Mode {
        std::vector<double> latency, writer_cpu, reader_cpu;
        int sent = 0;
      } modes[2];
      for (int rep = 0; rep < o.repeats; ++rep) {
        for (int secure = 0; secure < 2; ++secure) {
          const std::string topic = "v2v_features_" + o.topic_prefix + "_" + VendorName(v) + "_" + std::to_string(size) + "_" +
                                    std::to_string(rep) + (secure ? "_secure" : "_plain");
          V2V_ASSIGN_OR_RETURN(const ProbeResult run, Probe(o, peer, v, false, size, topic, secure ? o.pki : ""));
          Mode& m = modes[secure];
          m.latency.insert(m.latency.end(), run.latency_ms.begin(), run.latency_ms.end());
          m.sent += o.frames;
          m.writer_cpu.push_back(run.writer_cpu_ms / o.frames);
          m.reader_cpu.push_back(run.reader_frames > 1 ? run.reader_cpu_ms / (run.reader_frames - 1) : 0.0);
          if (progress) progress(++done, total);
        }
      }
      double plain_median = 0, plain_cpu = 0;
      for (int secure = 0; secure < 2; ++secure) {
        const Mode& m = modes[secure];
        const double median = Quantile(m.latency, 0.5), p99 = Quantile(m.latency, 0.99);
        const double loss = 1.0 - static_cast<double>(m.latency.size()) / m.sent;
        const double wcpu = Quantile(m.writer_cpu, 0.5), rcpu = Quantile(m.reader_cpu, 0.5);
        if (!secure) plain_median = median, plain_cpu = wcpu + rcpu;
        const double lat_ratio = secure && plain_median > 0 ? median / plain_median : 1.0;
        const double cpu_ratio = secure && plain_cpu > 0 ? (wcpu + rcpu) / plain_cpu : 1.0;
        results.push_back({{"vendor", VendorName(v)}, {"bytes", size}, {"mode", secure ? "secure" : "plain"}, {"frames", m.sent},
                           {"received", m.latency.size()}, {"median_ms", median}, {"p99_ms", p99}, {"loss", loss},
                           {"writer_cpu_ms_per_frame", wcpu}, {"reader_cpu_ms_per_frame", rcpu},
                           {"writer_cpu_ms_per_frame_runs", m.writer_cpu}, {"reader_cpu_ms_per_frame_runs", m.reader_cpu},
                           {"latency_ratio", secure ? json(lat_ratio) : json(nullptr)},
                           {"cpu_ratio", secure ? json(cpu_ratio) : json(nullptr)}});
        char row[320];
        std::snprintf(row, sizeof row, "| %s | %zu KB | %s | %.2f | %.2f | %.1f %% | %.3f | %.3f | %s | %s |\n", VendorName(v),
                      size / 1000, secure ? "DDS Security" : "plain", median, p99, 100 * loss, wcpu, rcpu,
                      secure ? Fmt("%.2f", lat_ratio).c_str() : "", secure ? Fmt("%.2f", cpu_ratio).c_str() : "");
        t += row;
      }
    }
  }
  TransportBenchOptions settings_of = o;  // the settings bind mutable fields
  const json j{{"frames_per_run", o.frames},
               {"repeats", o.repeats},
               {"rate_hz", 10},
               {"qos", "best effort, keep last 64"},
               {"governance", "discovery+liveliness ENCRYPT, data ENCRYPT (AES-GCM), rtps NONE, read/write access control"},
               {"cpu", "process CPU (all DDS threads): writer while publishing, reader from its first frame to its last"},
               {"results", results},
               {"options", SettingsToJson(TransportBenchSettings(settings_of, true))}};
  return BenchReport{j.dump(2), t};
}

}  // namespace v2v::runtime
