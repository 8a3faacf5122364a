// WriterRegistry: a directory that the nodes of one fleet on one host share (`v2v fleet` uses
// OUT/writers), where each node names the DDS writers that speak for it: writers_<id>.txt,
// "v2v-writers 1", one writer id per line (Writer::Id(), hex), "end"; written to a temporary
// name and renamed, so a reader sees a whole file or none. A receiver pins each peer's id to
// the writers its file names (SenderBindings::Pin): on a plain DDS bus no other writer can
// then win the id by speaking for it first, however its samples arrive.
//
// Trusted: the directory (the user's own) and the GUID each sample carries. A program forging
// RTPS GUIDs on the wire is stopped only by DDS Security (--secure). A file older than the
// reading node's start by more than kStaleS is another run's and is ignored, as is one that
// is cut, malformed or names no writer (Lookup: nullopt; the node tries again later).
#pragma once

#include <cstdint>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::runtime {

class WriterRegistry {
 public:
  static constexpr double kStaleS = 60.0;

  // `not_before`: files last written before this (unix seconds) are stale.
  WriterRegistry(std::string dir, std::time_t not_before) : dir_(std::move(dir)), not_before_(not_before) {}

  // Writes this node's file (creates the directory).
  Status Publish(uint32_t id, const std::vector<uint64_t>& writers) const;
  // The writers `id` named, if its file is there, fresh and whole.
  std::optional<std::vector<uint64_t>> Lookup(uint32_t id) const;

  std::string PathOf(uint32_t id) const;

 private:
  std::string dir_;
  std::time_t not_before_;
};

}  // namespace v2v::runtime
