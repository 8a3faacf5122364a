// The output network's four Inception blocks at int8 for inference (--precision int8): the
// head is the largest dense stage of a vehicle's sweep (issue 24), and int8 convolutions
// run ~2.5x faster than bfloat16 ones on this kind of host (docs/bench/vehicle.md).
//
// Static quantisation: every activation between the blocks' convolutions stays quint8 with
// a fixed scale and zero point taken from its range on val frames (Int8Calibration, measured
// with Int8Observer while the float32 head runs: `v2v eval --calibrate-int8`); weights are
// qint8 per output channel, each BatchNorm folded into its conv. The detection and forecast
// 1 x 1 convs after the blocks stay float32. Runs on torch's oneDNN quantized engine (this
// libtorch has no FBGEMM). Why the calibration is a file beside the weights
// (`model.int8.json` for `model.pt`) and not in them: the weights files stay plain state
// dicts every loader reads; the file names the weights' CRC-32C, so a stale one is refused.
// Include from .cc files only (torch headers).
#pragma once

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/status.h"

namespace v2v::perception {

struct OutputNetworkImpl;

// The smallest and largest value an activation took (0 always inside: a zero point exists).
struct ActivationRange {
  float lo = 0, hi = 0;
  void Add(const torch::Tensor& t);
  // quint8 parameters covering [lo, hi]: scale = (hi - lo) / 255, zero point = -lo / scale.
  double Scale() const;
  int64_t ZeroPoint() const;
};

struct Int8Calibration {
  // Per Inception block: its input, its three branches (one range, so their concatenation
  // needs no requantisation), its 1 x 1 projection before the residual, and its output.
  struct Block {
    ActivationRange in, branches, project, out;
  };
  std::vector<Block> blocks;
  uint32_t weights_crc32c = 0;   // of the weights file the ranges were measured with
  std::string weights;           // its path as given
  int64_t frames = 0;            // output-network runs observed
  std::string measured_with;     // e.g. "v2v eval --method v2vnet+codec --split val ..."
};

// `model.pt` -> `model.int8.json` (any extension replaced; none: appended).
std::string Int8CalibrationPath(const std::string& weights_path);
// CRC-32C of a file's bytes (the calibration's stale check).
StatusOr<uint32_t> FileCrc32c(const std::string& path);
Status SaveInt8Calibration(const Int8Calibration& c, const std::string& path);
// Reads `path`; a file whose CRC does not match `weights_path`'s, or that is malformed, is
// an error.
StatusOr<Int8Calibration> LoadInt8Calibration(const std::string& path, const std::string& weights_path);

// Records activation ranges while the float32 head runs (OutputNetworkImpl::observer).
// Thread-safe: evaluation runs frames on several threads.
class Int8Observer {
 public:
  void Record(size_t block, const torch::Tensor& in, const std::array<torch::Tensor, 3>& branches,
              const torch::Tensor& project, const torch::Tensor& out);
  Int8Calibration Ranges() const;

 private:
  mutable std::mutex mu_;
  Int8Calibration ranges_;
};

// The blocks of one output network, quantised. Made once per weights (a later change to the
// float weights is not seen: make it again).
class Int8Blocks {
 public:
  // Needs torch's oneDNN quantized engine, and a calibration with one entry per block.
  static StatusOr<std::shared_ptr<const Int8Blocks>> Make(const OutputNetworkImpl& head, const Int8Calibration& c);
  // z (N x C x h x w, float32) -> the last block's output, float32.
  torch::Tensor Forward(const torch::Tensor& z) const;

  struct Block;
  ~Int8Blocks();

 private:
  Int8Blocks() = default;
  double in_scale_ = 1;
  int64_t in_zero_point_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;
};

}  // namespace v2v::perception
