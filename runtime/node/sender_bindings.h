// SenderBindings: which DDS writer speaks for each sender id, per topic. The first writer whose
// sample for an id is accepted binds it; a sample claiming that id from any other writer is an
// identity_conflict, judged before the rate limiter, the sequence claims and plausibility, so
// a spoofer of a bound id cannot spend its budget, take its seqs, move its plausibility
// reference or push its window forward. A bound writer silent for release_ns (a vehicle that
// restarted comes back with a new writer) lets the next accepted writer bind the id: a rebind,
// counted. Per binding it also counts the writer's sequence numbers that never arrived.
//
// Plain DDS cannot authenticate a writer: one that speaks for an id before its vehicle does
// would win it (and the vehicle's frames would be the conflicts). Pin closes that where the
// sender's writers are known from a trusted channel (runtime/node/writer_registry.h: the
// fleet's directory): a pinned id is spoken for by its named writers only, on every topic,
// never released, and a first-come binding of another writer is dropped. DDS Security's
// partitions close it without a shared directory and against forged GUIDs
// (runtime/transport/security.h: identity_mismatch). Writer id 0 (a transport that names no
// writer) is never bound. Header-only: a map lookup per sample.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace v2v::runtime {

class SenderBindings {
 public:
  explicit SenderBindings(int64_t release_ns = 1'000'000'000) : release_ns_(release_ns) {}

  // Whether `writer` may not speak for `sender` on topic `topic` at `now_ns`.
  bool Conflicts(uint32_t sender, int topic, uint64_t writer, int64_t now_ns) const {
    if (writer == 0) return false;
    if (auto p = pinned_.find(sender); p != pinned_.end()) return p->second.count(writer) == 0;
    auto it = bound_.find({sender, topic});
    return it != bound_.end() && it->second.writer != writer && now_ns - it->second.last_ns < release_ns_;
  }

  // A sample of `writer` for `sender` was accepted: binds the id (or rebinds a released one)
  // and refreshes it.
  void Accepted(uint32_t sender, int topic, uint64_t writer, int64_t now_ns) {
    if (writer == 0) return;
    auto [it, fresh] = bound_.try_emplace({sender, topic}, Binding{writer, now_ns});
    Binding& b = it->second;
    if (!fresh && b.writer != writer) {  // a new writer: its numbering starts afresh
      ++rebinds_;
      b = Binding{writer, now_ns};
    }
    b.last_ns = std::max(now_ns, b.last_ns);
  }

  // Only `writers` speak for `sender` from now on (replaces an earlier pin).
  void Pin(uint32_t sender, const std::vector<uint64_t>& writers) {
    pinned_[sender] = std::set<uint64_t>(writers.begin(), writers.end());
    for (auto it = bound_.begin(); it != bound_.end();) {
      const bool stranger = it->first.first == sender && pinned_[sender].count(it->second.writer) == 0;
      it = stranger ? bound_.erase(it) : std::next(it);
    }
  }
  bool Pinned(uint32_t sender) const { return pinned_.count(sender) > 0; }

  // Any sample for `sender` on `topic`: from its bound writer, a seq that jumps ahead by more
  // than one leaves numbers that never reached the node (lost or overwritten in DDS before it
  // took them, or never sent): counted as unseen.
  void Observe(uint32_t sender, int topic, uint64_t writer, uint64_t seq) {
    auto it = bound_.find({sender, topic});
    if (writer == 0 || it == bound_.end() || it->second.writer != writer) return;
    Binding& b = it->second;
    if (b.has_seq && seq > b.newest_seq + 1) unseen_ += seq - b.newest_seq - 1;
    if (!b.has_seq || seq > b.newest_seq) b.newest_seq = seq, b.has_seq = true;
  }

  uint64_t rebinds() const { return rebinds_; }
  uint64_t unseen() const { return unseen_; }

 private:
  struct Binding {
    uint64_t writer = 0;
    int64_t last_ns = 0;
    bool has_seq = false;
    uint64_t newest_seq = 0;
  };
  int64_t release_ns_;
  std::map<std::pair<uint32_t, int>, Binding> bound_;
  std::map<uint32_t, std::set<uint64_t>> pinned_;
  uint64_t rebinds_ = 0, unseen_ = 0;
};

}  // namespace v2v::runtime
