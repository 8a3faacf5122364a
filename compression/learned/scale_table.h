// The Gaussian conditional's scale table, shared by training (hyperprior_net), the
// deterministic index computation (hyper_synthesis) and the table export. Frozen per model
// file format version: changing it changes every bitstream.
#pragma once

namespace v2v::compression {

inline constexpr int kScaleLevels = 64;
inline constexpr double kScaleMin = 0.11;
inline constexpr double kScaleMax = 64.0;

}  // namespace v2v::compression
