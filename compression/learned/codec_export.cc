#include "compression/learned/codec_export.h"

#include <cmath>

namespace v2v::compression {
namespace {

void WriteTables(torch::serialize::OutputArchive& out, const std::string& name, const std::vector<CdfTable>& tables) {
  std::vector<int64_t> flat, lengths, offsets;
  for (const CdfTable& t : tables) {
    flat.insert(flat.end(), t.cdf.begin(), t.cdf.end());
    lengths.push_back(static_cast<int64_t>(t.cdf.size()));
    offsets.push_back(t.offset);
  }
  out.write(name + "_cdf", torch::tensor(flat, torch::kInt64));
  out.write(name + "_len", torch::tensor(lengths, torch::kInt64));
  out.write(name + "_off", torch::tensor(offsets, torch::kInt64));
}

}  // namespace

std::vector<CdfTable> FactorizedTables(HyperpriorNet& net) {
  torch::NoGradGuard g;
  const int c = net->config.w_channels;
  const int n = 2 * kHyperRange + 1;
  // Every channel at every integer value: N=1 x C x 1 x n.
  const torch::Tensor v = torch::arange(-kHyperRange, kHyperRange + 1, torch::kFloat32).view({1, 1, 1, n}).expand({1, c, 1, n});
  const torch::Tensor lik = net->density->Likelihood(v.contiguous()).to(torch::kFloat64).contiguous();
  std::vector<CdfTable> tables;
  for (int ch = 0; ch < c; ++ch) {
    std::vector<double> pmf(n);
    for (int k = 0; k < n; ++k) pmf[k] = lik[0][ch][0][k].item<double>();
    tables.push_back(MakeCdfTable(pmf, -kHyperRange).value());
  }
  return tables;
}

std::vector<CdfTable> GaussianTables() {
  std::vector<CdfTable> tables;
  for (double s : ScaleTable()) {
    const int r = static_cast<int>(std::ceil(6.5 * s)) + 1;
    std::vector<double> pmf(2 * r + 1);
    for (int k = -r; k <= r; ++k)
      pmf[k + r] = 0.5 * (std::erfc(-(k + 0.5) / (s * std::sqrt(2.0))) - std::erfc(-(k - 0.5) / (s * std::sqrt(2.0))));
    tables.push_back(MakeCdfTable(pmf, -r).value());
  }
  return tables;
}

Status ExportLearnedCodec(HyperpriorNet& net, const std::string& path) {
  try {
    torch::serialize::OutputArchive out;
    net->save(out);
    const HyperpriorConfig& c = net->config;
    std::vector<int64_t> config = {c.z_channels,   c.y_channels,         c.w_channels,  c.analysis_hidden,
                                   c.hyper_hidden, c.hyper_synth_hidden, c.synth_hidden};
    if (c.context) config.push_back(1);  // models without the context keep the seven-field config
    out.write("codec.config", torch::tensor(config, torch::kInt64));
    WriteTables(out, "codec.w", FactorizedTables(net));
    WriteTables(out, "codec.y", GaussianTables());
    out.save_to(path);
  } catch (const std::exception& e) {
    return IoError("cannot write codec model " + path + ": " + e.what());
  }
  return Status::Ok();
}

}  // namespace v2v::compression
