// Freezes a trained HyperpriorNet into a model file LoadLearnedCodec reads: the network's
// parameters plus integer CDF tables (factorised per w channel, Gaussian per table scale).
// Torch in this header: include only from training code.
#pragma once

#include <string>
#include <vector>

#include "compression/learned/hyperprior_net.h"
#include "compression/rans_coder.h"
#include "core/status.h"

namespace v2v::compression {

// Values of round(w) the factorised tables cover per channel: -kHyperRange..kHyperRange.
inline constexpr int kHyperRange = 32;

std::vector<CdfTable> FactorizedTables(HyperpriorNet& net);
std::vector<CdfTable> GaussianTables();
Status ExportLearnedCodec(HyperpriorNet& net, const std::string& path);

}  // namespace v2v::compression
