// Exponential moving average of a module's parameters during training (Polyak averaging):
// after each optimiser step avg = d * avg + (1 - d) * w with d = min(decay, (1 + step) /
// (10 + step)), so early averages do not cling to the initial weights. The averaged weights
// are what a run ships (they smooth the noise of small batches); the raw ones stay in the
// checkpoint, and the average is written into the checkpoint (Write/Read as its extra state)
// so a resumed run continues it exactly.
// Torch in this header: include only from training .cc files.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

namespace v2v::perception {

class WeightAverage {
 public:
  // Starts the average at the module's current parameters. decay in (0, 1).
  WeightAverage(torch::nn::Module& net, double decay);

  // Folds the module's parameters in; step counts the optimiser steps done (1 after the first).
  void Update(torch::nn::Module& net, int step);
  // Writes the average into the module's parameters (buffers are left as they are).
  void CopyTo(torch::nn::Module& net) const;

  void Write(torch::serialize::OutputArchive& out) const;
  // Throws when the archive lacks a parameter or holds one of another shape.
  void Read(torch::serialize::InputArchive& in);

 private:
  double decay_;
  std::vector<std::string> names_;
  std::vector<torch::Tensor> avg_;
};

}  // namespace v2v::perception
