#include "perception/train/weight_average.h"

#include <algorithm>

#include <stdexcept>

namespace v2v::perception {

WeightAverage::WeightAverage(torch::nn::Module& net, double decay) : decay_(decay) {
  torch::NoGradGuard ng;
  for (const auto& p : net.named_parameters(true)) {
    names_.push_back(p.key());
    avg_.push_back(p.value().detach().clone());
  }
}

void WeightAverage::Update(torch::nn::Module& net, int step) {
  torch::NoGradGuard ng;
  const double d = std::min(decay_, (1.0 + step) / (10.0 + step));
  const auto params = net.named_parameters(true);
  for (size_t i = 0; i < avg_.size(); ++i) avg_[i].mul_(d).add_(params[names_[i]].detach(), 1.0 - d);
}

void WeightAverage::CopyTo(torch::nn::Module& net) const {
  torch::NoGradGuard ng;
  auto params = net.named_parameters(true);
  for (size_t i = 0; i < avg_.size(); ++i) params[names_[i]].copy_(avg_[i]);
}

void WeightAverage::Write(torch::serialize::OutputArchive& out) const {
  for (size_t i = 0; i < avg_.size(); ++i) out.write(names_[i], avg_[i]);
}

void WeightAverage::Read(torch::serialize::InputArchive& in) {
  for (size_t i = 0; i < avg_.size(); ++i) {
    torch::Tensor t;
    in.read(names_[i], t);
    if (!t.sizes().equals(avg_[i].sizes())) throw std::runtime_error("weight average: " + names_[i] + " has another shape");
    avg_[i] = t;
  }
}

}  // namespace v2v::perception
