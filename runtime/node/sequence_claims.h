// SequenceClaims: the first sample of a (sender, seq) wins. A second sample claiming a
// (sender, seq) already taken — a replay of an old frame under its current header, a
// forged copy, a DDS redelivery — is a duplicate and never replaces the first, so the frame
// a receiver fuses is the one that arrived first, and the link model is charged once.
// Remembers the last kHorizon sequence numbers per sender; one below that horizon is too
// old to fuse anyway (the fusion window counts it out of order or stale). Header-only: a
// set lookup per sample on the receive path.
#pragma once

#include <cstdint>
#include <map>
#include <set>

namespace v2v::runtime {

class SequenceClaims {
 public:
  static constexpr uint64_t kHorizon = 256;

  // True the first time (sender, seq) is claimed; false for a duplicate.
  bool Claim(uint32_t sender, uint64_t seq) {
    Claimed& c = claimed_[sender];
    if (c.newest >= kHorizon && seq < c.newest - kHorizon) return true;  // below the horizon: the window's business
    if (!c.seqs.insert(seq).second) return false;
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
