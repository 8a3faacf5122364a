// TransportProbe: what `v2v bench transport` and `v2v bench security` measure — one writer in
// this process sending FeatureFrames of a size at a fixed rate to one reader in another
// process (a peer started by the caller's command, so each side has its own DDS participant
// and its own CPU clock), through the v2v Transport or the raw vendor path, plain or under DDS
// Security: one-way latency per frame (the sender's wall clock in the header; one host) and
// each side's process CPU.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime {

struct ProbeOptions {
  Vendor vendor = Vendor::kCyclone;
  bool raw = false;       // the raw vendor path (runtime/transport/raw_path.h) instead of ours
  size_t bytes = 30'000;  // payload per frame
  int frames = 50;
  int rate_hz = 10;
  std::string topic;
  // DDS Security: the writer as vehicle_0 (partition sdv_0), the reader as vehicle_1
  // (partition sdv_*), as in a secure fleet; "" plain.
  std::string pki;
};

struct ProbeResult {
  std::vector<double> latency_ms;  // one-way, per received frame
  double writer_cpu_ms = 0;        // writer process CPU while publishing
  double reader_cpu_ms = 0;        // reader process CPU from its first frame to its last
  int reader_frames = 0;
};

// The reader's side, run in the peer process: takes `options.frames` frames (or gives up 3 s
// after the last, 60 s after the start) and writes them to `out_path` ("SEQ LATENCY_NS" lines,
// then "cpu MS FRAMES").
Status RunProbeReader(const ProbeOptions& options, const std::string& out_path);

// The command that starts the peer: runs RunProbeReader(options, out_path) in a new process
// (e.g. `v2v bench transport-peer ...`).
using ProbePeerCommand = std::function<std::vector<std::string>(const ProbeOptions& options, const std::string& out_path)>;

// Forks and execs the peer, then writes: waits for the match and 0.7 s of discovery, sends
// at rate_hz, waits for the peer to end, reads what it wrote.
StatusOr<ProbeResult> RunTransportProbe(const ProbeOptions& options, const ProbePeerCommand& peer);

}  // namespace v2v::runtime
