#include "compression/learned/bitstream_inspect.h"

#include <algorithm>
#include <cstdio>

#include "compression/bitstream_container.h"
#include "compression/learned/learned_codec.h"
#include "core/crc32c.h"
#include "core/model_paths.h"

namespace v2v::compression {

StatusOr<BitstreamInspection> InspectBitstream(const std::vector<uint8_t>& b, const std::string& codec_weights) {
  ContainerError e;
  V2V_ASSIGN_OR_RETURN(const ContainerView v, ParseContainer(b.data(), b.size(), &e));
  const std::string text = DescribeContainer(v, b.size());
  const bool learned = v.header.codec == CodecId::kLearnedHyperprior || v.header.codec == CodecId::kLearnedSparse;
  if (!learned || codec_weights.empty()) return BitstreamInspection{text, Status::Ok()};
  auto codec = LoadLearnedCodec(ResolveModelPath(codec_weights));
  if (!codec.ok()) return BitstreamInspection{text, codec.status()};
  auto decoded = (*codec)->Decode(b.data(), b.size());
  if (!decoded.ok()) return BitstreamInspection{text, decoded.status()};
  const FeatureMap& m = *decoded;
  double sum = 0, mx = 0;
  int64_t nonzero = 0;
  for (float x : m.data) sum += x, mx = std::max<double>(mx, x), nonzero += x != 0;
  char line[256];
  std::snprintf(line, sizeof line, "decoded    mean %.4f, max %.4f, %.1f %% non-zero\ndecoded crc32c 0x%08x\n", sum / m.data.size(), mx,
                100.0 * nonzero / m.data.size(), Crc32c(reinterpret_cast<const uint8_t*>(m.data.data()), m.data.size() * sizeof(float)));
  return BitstreamInspection{text + line, Status::Ok()};
}

}  // namespace v2v::compression
