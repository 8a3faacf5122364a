#include "runtime/link/link_model.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>

namespace v2v::runtime {
namespace {

uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A reproducible stream per (seed, sender, receiver, seq): outcomes do not depend on the
// order in which frames were submitted.
class LinkRng {
 public:
  LinkRng(uint64_t seed, uint32_t sender, uint32_t receiver, uint64_t seq)
      : s_(Mix(Mix(Mix(seed) ^ sender) ^ (static_cast<uint64_t>(receiver) << 32)) ^ Mix(seq)) {}
  double Uniform() { return static_cast<double>(Mix(s_++) >> 11) * 0x1.0p-53; }
  double Normal() {
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t s_;
};

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

// Removes from `pending` the frames ready by `horizon` and returns them in settling order:
// ready time, then sender and sequence number (a total order, so every receiver settles the
// same frames the same way).
std::vector<Transmission> TakeReady(std::vector<Transmission>* pending, int64_t horizon) {
  std::vector<Transmission> ready, keep;
  for (const Transmission& t : *pending) (t.ready_ns <= horizon ? ready : keep).push_back(t);
  *pending = std::move(keep);
  std::sort(ready.begin(), ready.end(), [](const Transmission& a, const Transmission& b) {
    return std::tie(a.ready_ns, a.sender, a.seq) < std::tie(b.ready_ns, b.sender, b.seq);
  });
  return ready;
}

// Linear interpolation in the (distance, rate) table, clamped at both ends.
double TableRate(const std::vector<std::pair<double, double>>& tab, double d) {
  if (d <= tab.front().first) return tab.front().second;
  for (size_t i = 1; i < tab.size(); ++i) {
    if (d <= tab[i].first) {
      const double u = (d - tab[i - 1].first) / (tab[i].first - tab[i - 1].first);
      return tab[i - 1].second + u * (tab[i].second - tab[i - 1].second);
    }
  }
  return tab.back().second;
}

class IdealLink final : public LinkModel {
 public:
  void SetReceiverPosition(const Eigen::Vector2d&) override {}
  void Submit(const Transmission& t) override { pending_.push_back(t); }
  std::vector<LinkOutcome> Advance(int64_t now_ns) override {
    std::vector<LinkOutcome> out;
    for (const Transmission& t : TakeReady(&pending_, now_ns))
      out.push_back({t.sender, t.seq, true, LinkDrop::kNone, t.ready_ns, t.ready_ns, 0.0});
    return out;
  }

 private:
  std::vector<Transmission> pending_;
};

class RadioLink final : public LinkModel {
 public:
  RadioLink(const LinkOptions& o, uint32_t receiver) : o_(o), receiver_(receiver) {}

  void SetReceiverPosition(const Eigen::Vector2d& p) override { position_ = p; }
  void Submit(const Transmission& t) override { pending_.push_back(t); }

  std::vector<LinkOutcome> Advance(int64_t now_ns) override {
    const int64_t horizon = now_ns - Ns(o_.settle_s);
    const std::vector<Transmission> ready = TakeReady(&pending_, horizon);
    std::vector<LinkOutcome> out;
    for (const Transmission& t : ready) {
      Drain(t.ready_ns, &out);
      const double d = (t.sender_position - position_).norm();
      if (d > o_.carrier_sense_range_m) {
        out.push_back({t.sender, t.seq, false, LinkDrop::kOutOfRange, 0, 0, 0.0});
        continue;
      }
      waiting_.push_back({t, d});
      int from_sender = 0;
      for (const Waiting& w : waiting_) from_sender += w.t.sender == t.sender;
      if (from_sender > o_.queue_limit) {  // drop this sender's oldest waiting frame
        auto it = std::find_if(waiting_.begin(), waiting_.end(), [&](const Waiting& w) { return w.t.sender == t.sender; });
        out.push_back({it->t.sender, it->t.seq, false, LinkDrop::kQueueOverflow, 0, 0, 0.0});
        waiting_.erase(it);
      }
    }
    Drain(horizon, &out);
    return out;
  }

 private:
  struct Waiting {
    Transmission t;
    double distance;
  };

  // Starts, in FIFO order, every waiting frame whose transmission begins by time `t`.
  void Drain(int64_t t, std::vector<LinkOutcome>* out) {
    while (!waiting_.empty()) {
      const Waiting& w = waiting_.front();
      const int64_t start = std::max(busy_until_, w.t.ready_ns);
      if (start > t) return;
      // Airtime at the rate for this distance (the table without the range cut-off, so
      // out-of-range senders still occupy the channel they are heard on).
      const double rate = std::max(0.1, TableRate(o_.rate_table, w.distance) * o_.rate_scale);
      const int64_t end = start + Ns(static_cast<double>(w.t.bytes) * 8.0 / (rate * 1e6));
      busy_until_ = end;
      LinkOutcome r{w.t.sender, w.t.seq, false, LinkDrop::kNone, start, 0, rate};
      if (w.distance > o_.range_m) {
        r.drop = LinkDrop::kOutOfRange;
      } else if (Lost(w)) {
        r.drop = LinkDrop::kLost;
      } else {
        LinkRng rng(o_.seed ^ 0x51ull, w.t.sender, receiver_, w.t.seq);
        const double latency = std::max(0.0, o_.access_latency_s + o_.jitter_sigma_s * rng.Normal());
        r.delivered = true;
        r.arrival_ns = end + Ns(latency);
      }
      out->push_back(r);
      waiting_.pop_front();
    }
  }

  bool Lost(const Waiting& w) {
    LinkRng rng(o_.seed, w.t.sender, receiver_, w.t.seq);
    const double per = FragmentErrorRate(o_, w.distance);
    const int64_t fragments = std::max<int64_t>(1, (static_cast<int64_t>(w.t.bytes) + o_.fragment_bytes - 1) / o_.fragment_bytes);
    if (!o_.gilbert_elliott) {
      const double p_ok = std::pow(1.0 - per, static_cast<double>(fragments));
      return rng.Uniform() >= p_ok;
    }
    bool& bad = ge_bad_[w.t.sender];
    bool lost = false;
    for (int64_t i = 0; i < fragments; ++i) {
      bad = bad ? rng.Uniform() >= o_.ge_p_bad_to_good : rng.Uniform() < o_.ge_p_good_to_bad;
      if (rng.Uniform() < (bad ? o_.ge_loss_bad : per)) lost = true;
    }
    return lost;
  }

  LinkOptions o_;
  uint32_t receiver_;
  Eigen::Vector2d position_ = Eigen::Vector2d::Zero();
  std::vector<Transmission> pending_;
  std::deque<Waiting> waiting_;
  int64_t busy_until_ = INT64_MIN / 2;
  std::map<uint32_t, bool> ge_bad_;
};

class TraceLink final : public LinkModel {
 public:
  TraceLink(std::map<std::pair<uint32_t, uint64_t>, std::pair<double, bool>> trace) : trace_(std::move(trace)) {}
  void SetReceiverPosition(const Eigen::Vector2d&) override {}
  void Submit(const Transmission& t) override { pending_.push_back(t); }
  std::vector<LinkOutcome> Advance(int64_t now_ns) override {
    std::vector<LinkOutcome> out;
    for (const Transmission& t : TakeReady(&pending_, now_ns)) {
      auto it = trace_.find({t.sender, t.seq});
      // Frames the trace does not list were not received when it was recorded.
      if (it == trace_.end() || it->second.second) {
        out.push_back({t.sender, t.seq, false, LinkDrop::kLost, 0, 0, 0.0});
      } else {
        out.push_back({t.sender, t.seq, true, LinkDrop::kNone, t.ready_ns, t.ready_ns + Ns(it->second.first), 0.0});
      }
    }
    return out;
  }

 private:
  std::map<std::pair<uint32_t, uint64_t>, std::pair<double, bool>> trace_;
  std::vector<Transmission> pending_;
};

}  // namespace

const char* LinkDropName(LinkDrop d) {
  switch (d) {
    case LinkDrop::kNone: return "none";
    case LinkDrop::kOutOfRange: return "out_of_range";
    case LinkDrop::kQueueOverflow: return "queue_overflow";
    case LinkDrop::kLost: return "lost";
  }
  return "?";
}

StatusOr<LinkPolicy> ParseLinkPolicy(const std::string& name) {
  if (name == "ideal") return LinkPolicy::kIdeal;
  if (name == "radio") return LinkPolicy::kRadio;
  if (name == "trace") return LinkPolicy::kTrace;
  return InvalidArgumentError("unknown link policy '" + name + "' (ideal, radio or trace)");
}

double RateAtDistance(const LinkOptions& o, double d) {
  return d > o.range_m ? 0.0 : TableRate(o.rate_table, d) * o.rate_scale;
}

double FragmentErrorRate(const LinkOptions& o, double d) {
  const double u = std::clamp(d / o.range_m, 0.0, 1.0);
  return o.per_near + (o.per_at_range - o.per_near) * u * u;
}

StatusOr<std::unique_ptr<LinkModel>> CreateLinkModel(const LinkOptions& o, uint32_t receiver_id) {
  if (o.rate_table.empty()) return InvalidArgumentError("link: rate_table must not be empty");
  for (size_t i = 1; i < o.rate_table.size(); ++i)
    if (o.rate_table[i].first <= o.rate_table[i - 1].first)
      return InvalidArgumentError("link: rate_table distances must increase");
  for (const auto& [d, r] : o.rate_table)
    if (d < 0 || r <= 0) return InvalidArgumentError("link: rate_table needs distances >= 0 and rates > 0");
  if (o.range_m <= 0 || o.rate_scale <= 0 || o.queue_limit < 1 || o.fragment_bytes < 1)
    return InvalidArgumentError("link: range_m, rate_scale must be > 0, queue_limit and fragment_bytes >= 1");
  if (o.per_near < 0 || o.per_near > 1 || o.per_at_range < 0 || o.per_at_range > 1)
    return InvalidArgumentError("link: packet error rates must be in [0, 1]");
  switch (o.policy) {
    case LinkPolicy::kIdeal: return std::unique_ptr<LinkModel>(new IdealLink());
    case LinkPolicy::kRadio: return std::unique_ptr<LinkModel>(new RadioLink(o, receiver_id));
    case LinkPolicy::kTrace: break;
  }
  std::ifstream in(o.trace_file);
  if (!in) return NotFoundError("link: cannot open trace file '" + o.trace_file + "'");
  std::map<std::pair<uint32_t, uint64_t>, std::pair<double, bool>> trace;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string receiver;
    uint32_t sender = 0;
    uint64_t seq = 0;
    double delay = 0;
    int lost = 0;
    if (!(ss >> sender >> receiver >> seq >> delay >> lost) || delay < 0 || (lost != 0 && lost != 1))
      return DataLossError("link: " + o.trace_file + ":" + std::to_string(n) +
                           ": expected 'sender receiver|* seq delay_s lost(0/1)'");
    if (receiver == "*" || receiver == std::to_string(receiver_id)) trace[{sender, seq}] = {delay, lost == 1};
  }
  return std::unique_ptr<LinkModel>(new TraceLink(std::move(trace)));
}

}  // namespace v2v::runtime
