// SequenceClaims: the first sample of a (sender, seq) wins. A second sample claiming a
// (sender, seq) already taken — a replay of an old frame under its current header, a
// forged copy, a DDS redelivery — is a duplicate and never replaces the first, so the frame
// a receiver fuses is the one that arrived first, and the link model is charged once.
// Remembers the last kHorizon sequence numbers per sender; one below that horizon cannot be
// told from a copy and could never be fused, so it is refused as too old. The node asks
// Check() before its rate limiter and Claim()s only a sample it accepts, so a sample dropped
// for another reason does not take the seq from the genuine one. Header-only: a set lookup
// per sample on the receive path.
#pragma once

#include <cstdint>
#include <map>
#include <set>

namespace v2v::runtime {

class SequenceClaims {
 public:
  static constexpr uint64_t kHorizon = 256;
  enum class Verdict : uint8_t { kFree, kTaken, kBeyondHorizon };

  Verdict Check(uint32_t sender, uint64_t seq) const {
    auto it = claimed_.find(sender);
    if (it == claimed_.end()) return Verdict::kFree;
    const Claimed& c = it->second;
    if (c.newest >= kHorizon && seq < c.newest - kHorizon) return Verdict::kBeyondHorizon;
    return c.seqs.count(seq) ? Verdict::kTaken : Verdict::kFree;
  }

  // Takes (sender, seq); true if it was free (Check() == kFree).
  bool Claim(uint32_t sender, uint64_t seq) {
    if (Check(sender, seq) != Verdict::kFree) return false;
    Claimed& c = claimed_[sender];
    c.seqs.insert(seq);
    if (seq > c.newest) c.newest = seq;
    while (!c.seqs.empty() && c.newest >= kHorizon && *c.seqs.begin() < c.newest - kHorizon) c.seqs.erase(c.seqs.begin());
    return true;
  }

 private:
  struct Claimed {
    uint64_t newest = 0;
    std::set<uint64_t> seqs;
  };
  std::map<uint32_t, Claimed> claimed_;
};

}  // namespace v2v::runtime
