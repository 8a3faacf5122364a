// `v2v bench transport` and `v2v bench security` (runtime/bench/transport_bench.h), and the
// hidden `bench transport-peer` each probe starts as its reader.
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "runtime/bench/transport_bench.h"
#include "runtime/transport/transport.h"

namespace v2v::cli {
namespace {

struct PeerArgs {
  runtime::ProbeOptions probe;
  std::string dds;
  std::string out;
};

// The probe's peer: this binary's hidden `bench transport-peer`.
runtime::ProbePeerCommand PeerCommand() {
  return [binary = SelfBinary()](const runtime::ProbeOptions& p, const std::string& out) {
    std::vector<std::string> args = {binary, "bench", "transport-peer", "--dds", runtime::VendorName(p.vendor), p.raw ? "--raw" : "--ours",
                                     "--topic", p.topic, "--frames", std::to_string(p.frames), "--out", out};
    if (!p.pki.empty()) args.insert(args.end(), {"--pki", p.pki});
    return args;
  };
}

struct BenchArgs {
  runtime::TransportBenchOptions options;
  std::string sizes;
  std::string out;
  bool security = false;
};

// Plain vs DDS Security: the fleet's governance (discovery and liveliness encrypted, data
// AES-GCM encrypted, read/write access control), same sizes, same process, both vendors.
void RunBench(const BenchArgs& a) {
  runtime::TransportBenchOptions o = a.options;
  auto sizes = runtime::ParseFrameSizes(a.sizes);
  Check(sizes.status());
  o.sizes = *sizes;
  o.topic_prefix = "bench_" + std::to_string(::getpid());
  if (a.security) {
    const std::string script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
    if (std::system(("bash '" + script + "' '" + o.pki + "' 2 >/dev/null").c_str()) != 0)
      throw CommandError("cannot make the fleet PKI with " + script);
  }
  const auto r = WithProgress(a.security ? "security runs" : "transport runs", [&](auto progress) {
    return a.security ? runtime::BenchSecurity(o, PeerCommand(), progress) : runtime::BenchTransport(o, PeerCommand(), progress);
  });
  EmitBenchReport(r, a.out, DescribeHostCpu(), 2);
}

}  // namespace

void AddBenchTransportCommands(CLI::App* bench) {
  {
    auto* cmd = bench->add_subcommand("security", "DDS Security vs plain: one-way latency and CPU, both vendors (ratios)");
    auto a = std::make_shared<BenchArgs>();
    a->security = true;
    a->options.frames = 100;
    a->options.repeats = 3;
    a->options.pki = "/tmp/v2v_bench_pki";
    a->sizes = "30000,300000";
    a->out = "bench_security.json";
    cmd->add_option("--frames", a->options.frames, "frames per run (10 Hz)")->capture_default_str()->check(CLI::Range(5, 10000));
    cmd->add_option("--sizes", a->sizes, "comma-separated frame sizes in bytes")->capture_default_str();
    cmd->add_option("--repeats", a->options.repeats, "alternating plain/secure runs per vendor and size")->capture_default_str()->check(CLI::Range(1, 100));
    cmd->add_option("--pki", a->options.pki, "fleet PKI directory (made if missing)")->capture_default_str();
    cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
    cmd->callback([a] { RunBench(*a); });
  }
  {
    auto* cmd = bench->add_subcommand("transport", "one-way latency and loss between two processes, ours vs raw vendor");
    auto a = std::make_shared<BenchArgs>();
    a->sizes = "30000,300000,1000000,3000000";
    a->out = "bench_transport.json";
    cmd->add_option("--frames", a->options.frames, "frames per run (10 Hz)")->capture_default_str()->check(CLI::Range(5, 10000));
    cmd->add_option("--sizes", a->sizes, "comma-separated frame sizes in bytes")->capture_default_str();
    cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
    cmd->callback([a] { RunBench(*a); });
  }
  {
    auto* cmd = bench->add_subcommand("transport-peer", "(internal) the receiving side of bench transport");
    cmd->group("");
    auto a = std::make_shared<PeerArgs>();
    cmd->add_option("--dds", a->dds)->required();
    cmd->add_flag("--raw,!--ours", a->probe.raw);
    cmd->add_option("--topic", a->probe.topic)->required();
    cmd->add_option("--frames", a->probe.frames);
    cmd->add_option("--out", a->out)->required();
    cmd->add_option("--pki", a->probe.pki);
    cmd->callback([a] {
      auto vendor = runtime::ParseVendor(a->dds);
      Check(vendor.status());
      a->probe.vendor = *vendor;
      Check(runtime::RunProbeReader(a->probe, a->out));
    });
  }
}

}  // namespace v2v::cli
