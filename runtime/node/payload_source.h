// PayloadSource: what a node publishes per sweep. The runtime never sees tensors; it
// gets bytes plus the shape and codec id that describe them. Until the perception and
// compression modules are wired in (issue "End to end"), SyntheticPayloadSource stands in
// with deterministic bytes of a realistic size (V2VNet messages are ~30 KB).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/status.h"
#include "runtime/messages.h"

namespace v2v::runtime {

struct Payload {
  uint16_t codec_id = 0;
  uint16_t codec_version = 0;
  uint32_t channels = 0, height = 0, width = 0;
  std::vector<uint8_t> bytes;
};

class PayloadSource {
 public:
  virtual ~PayloadSource() = default;
  virtual StatusOr<Payload> Produce(uint32_t sender, int frame) = 0;
};

class SyntheticPayloadSource final : public PayloadSource {
 public:
  explicit SyntheticPayloadSource(size_t bytes) : bytes_(bytes) {}
  StatusOr<Payload> Produce(uint32_t sender, int frame) override;

 private:
  size_t bytes_;
};

}  // namespace v2v::runtime
