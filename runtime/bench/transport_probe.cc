#include "runtime/bench/transport_probe.h"

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include "runtime/sim_clock.h"
#include "runtime/transport/raw_path.h"
#include "runtime/transport/security.h"

namespace v2v::runtime {
namespace {

QosProfile ProbeQos() {
  QosProfile q = SensorStreamQos();
  q.deadline_ns = 0;
  q.history_depth = 64;
  q.max_samples = 256;
  return q;
}

// "Ours" or "raw", one side.
struct Endpoint {
  std::unique_ptr<Transport> transport;
  std::unique_ptr<Writer> writer;
  std::unique_ptr<Reader> reader;
  std::unique_ptr<RawFeaturePath> raw;
  int Matched() { return raw ? raw->Matched() : (writer ? writer->GetStatus().matched : reader->GetStatus().matched); }
};

StatusOr<Endpoint> Open(const ProbeOptions& o, bool writer) {
  Endpoint e;
  if (o.raw) {
    V2V_ASSIGN_OR_RETURN(e.raw, CreateRawFeaturePath(o.vendor, writer, o.topic, ProbeQos()));
    return e;
  }
  TransportOptions options;
  QosProfile qos = ProbeQos();
  if (!o.pki.empty()) {
    V2V_ASSIGN_OR_RETURN(options.security, FleetPkiIdentity(o.pki, writer ? "vehicle_0" : "vehicle_1"));
    qos.partition = writer ? VehiclePartition(0) : kAnyVehiclePartition;
  }
  V2V_ASSIGN_OR_RETURN(e.transport, CreateTransport(o.vendor, options));
  if (writer) {
    V2V_ASSIGN_OR_RETURN(e.writer, e.transport->CreateWriter(TopicKind::kFeatureFrame, o.topic, qos));
  } else {
    V2V_ASSIGN_OR_RETURN(e.reader, e.transport->CreateReader(TopicKind::kFeatureFrame, o.topic, qos));
  }
  return e;
}

double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

}  // namespace

Status RunProbeReader(const ProbeOptions& o, const std::string& out_path) {
  V2V_ASSIGN_OR_RETURN(Endpoint e, Open(o, false));
  std::ofstream out(out_path);
  if (!out) return IoError("probe: cannot write " + out_path);
  double cpu_first = 0, cpu_last = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  int got = 0;
  while (got < o.frames) {
    const auto now = std::chrono::steady_clock::now();
    if (now - start > std::chrono::seconds(60) || (got > 0 && now - last > std::chrono::seconds(3))) break;
    std::vector<std::pair<uint64_t, int64_t>> seen;  // (seq, send time)
    if (e.raw) {
      e.raw->WaitForData(5'000'000);
      e.raw->Take(&seen);
    } else {
      e.reader->WaitForData(5'000'000);
      std::vector<Received> r;
      if (e.reader->Take(&r, 64).ok())
        for (const Received& s : r)
          if (const auto* f = std::get_if<FeatureFrame>(&s.message)) seen.emplace_back(f->header.seq, f->header.sweep_start_ns);
    }
    const int64_t wall = SimClock::WallNowNs();
    if (!seen.empty()) {
      cpu_last = ProcessCpuMs();
      if (got == 0) cpu_first = cpu_last;
      last = std::chrono::steady_clock::now();
    }
    for (const auto& [seq, sent] : seen) {
      out << seq << " " << (wall - sent) << "\n";
      ++got;
    }
  }
  out << "cpu " << (cpu_last - cpu_first) << " " << got << "\n";
  out.close();
  return out ? Status::Ok() : IoError("probe: cannot write " + out_path);
}

StatusOr<ProbeResult> RunTransportProbe(const ProbeOptions& o, const ProbePeerCommand& peer) {
  if (o.frames < 1 || o.rate_hz < 1 || o.bytes == 0) return InvalidArgumentError("probe: frames, rate and size must be positive");
  const std::string file = "/tmp/v2v_probe_" + std::to_string(::getpid()) + "_" + o.topic + ".txt";
  std::vector<std::string> args = peer(o, file);
  if (args.empty()) return InvalidArgumentError("probe: no peer command");
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  // The peer is exec'd, not just forked: a DDS library's threads do not survive a fork.
  const pid_t pid = fork();
  if (pid < 0) return InternalError("probe: fork failed");
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  ProbeResult r;
  int status = 0;
  {
    auto w = Open(o, true);
    if (!w.ok()) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return w.status();
    }
    for (int i = 0; i < 500 && w->Matched() == 0; ++i) {
      if (waitpid(pid, &status, WNOHANG) == pid)  // it never matched and is gone
        return InternalError("probe: the peer ended before it matched (exit status " + std::to_string(status) + ")");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(700));  // let discovery settle (see transport_test)
    FeatureFrame f;
    f.bitstream.resize(o.bytes);
    const double cpu0 = ProcessCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    const auto period = std::chrono::nanoseconds(1'000'000'000 / o.rate_hz);
    for (int i = 0; i < o.frames; ++i) {
      std::this_thread::sleep_until(t0 + i * period);
      const int64_t now = SimClock::WallNowNs();
      if (o.raw) {
        V2V_RETURN_IF_ERROR(w->raw->Publish(static_cast<uint64_t>(i), now, o.bytes));
      } else {
        f.header.seq = static_cast<uint64_t>(i);
        f.header.sweep_start_ns = now;
        V2V_RETURN_IF_ERROR(w->writer->Publish(f));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last frame's fragments leave
    r.writer_cpu_ms = ProcessCpuMs() - cpu0;
    waitpid(pid, &status, 0);
  }
  std::ifstream in(file);
  if (!in) return InternalError("probe: the peer wrote nothing (exit status " + std::to_string(status) + ")");
  bool finished = false;
  for (std::string word; in >> word;) {
    if (word == "cpu") {
      finished = static_cast<bool>(in >> r.reader_cpu_ms >> r.reader_frames);
      break;
    }
    int64_t ns = 0;
    in >> ns;
    r.latency_ms.push_back(static_cast<double>(ns) * 1e-6);
  }
  std::remove(file.c_str());
  if (!finished) return InternalError("probe: the peer's record is cut (exit status " + std::to_string(status) + ")");
  return r;
}

}  // namespace v2v::runtime
