// `v2v bench transport` and `v2v bench security` (runtime/bench/transport_bench.h), and the
// hidden `bench transport-peer` each probe starts as its reader.
#include <unistd.h>

#include <memory>

#include "cli/bench_output.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/setting_options.h"
#include "runtime/bench/transport_bench.h"
#include "runtime/transport/transport.h"

namespace v2v::cli {
namespace {

// The probe's peer: this binary's hidden `bench transport-peer`.
runtime::ProbePeerCommand PeerCommand() {
  return [binary = SelfBinary()](const runtime::ProbeOptions& p, const std::string& out) {
    std::vector<std::string> args = {binary, "bench", "transport-peer", "--dds", runtime::VendorName(p.vendor), p.raw ? "--raw" : "--ours",
                                     "--topic", p.topic, "--frames", std::to_string(p.frames), "--out", out};
    if (!p.pki.empty()) args.insert(args.end(), {"--pki", p.pki});
    return args;
  };
}

// Plain vs DDS Security (security): the fleet's governance (discovery and liveliness
// encrypted, data AES-GCM encrypted, read/write access control), same sizes, same process,
// both vendors.
void AddBench(CLI::App* bench, bool security, const char* help, std::string sizes, const std::string& out) {
  auto* cmd = bench->add_subcommand(security ? "security" : "transport", help);
  auto o = std::make_shared<runtime::TransportBenchOptions>();
  struct Files {
    std::string sizes, out;
  };
  auto a = std::make_shared<Files>(Files{std::move(sizes), out});
  if (security) o->frames = 100, o->repeats = 3, o->pki = "/tmp/v2v_bench_pki";
  AddSettingOptions(cmd, runtime::TransportBenchSettings(*o, security));
  cmd->add_option("--sizes", a->sizes, "comma-separated frame sizes in bytes")->capture_default_str();
  cmd->add_option("--out", a->out, "JSON file to write")->capture_default_str();
  cmd->callback([o, a, security] {
    auto parsed = runtime::ParseFrameSizes(a->sizes);
    Check(parsed.status());
    o->sizes = *parsed;
    o->topic_prefix = "bench_" + std::to_string(::getpid());
    if (security) o->pki_script = std::string(V2V_SOURCE_DIR) + "/deploy/security/make_fleet_pki.sh";
    const auto r = WithProgress(security ? "security runs" : "transport runs", [&](auto progress) {
      return security ? runtime::BenchSecurity(*o, PeerCommand(), progress) : runtime::BenchTransport(*o, PeerCommand(), progress);
    });
    EmitBenchReport(r, a->out, DescribeHostCpu(), 2);
  });
}

}  // namespace

void AddBenchTransportCommands(CLI::App* bench) {
  AddBench(bench, true, "DDS Security vs plain: one-way latency and CPU, both vendors (ratios)", "30000,300000", "bench_security.json");
  AddBench(bench, false, "one-way latency and loss between two processes, ours vs raw vendor", "30000,300000,1000000,3000000",
           "bench_transport.json");
  auto* cmd = bench->add_subcommand("transport-peer", "(internal) the receiving side of bench transport");
  cmd->group("");
  struct PeerArgs {
    runtime::ProbeOptions probe;
    std::string dds, out;
  };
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

}  // namespace v2v::cli
