// CodecBench: what `v2v bench codec` measures, on frames the caller brings — a feature codec's
// message sizes, ratio and coding times on real z; the rANS coder's throughput and overhead on
// a learned-codec-like symbol mix; Draco on real sweeps (sizes, times, point errors). Results
// as the JSON objects docs/bench/codec.json holds. Times are wall ms of the calling thread
// (the caller pins the torch threads). Torch-free: a learned codec's ideal code length comes
// in through a callback.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compression/draco_lidar_codec.h"
#include "compression/feature_codec.h"
#include "core/status.h"

namespace v2v::compression {

// The payload of one ETSI ITS-G5 GeoNetworking packet: a message up to this size is one
// radio packet, a larger one is fragmented (and each fragment is another chance to lose it).
inline constexpr size_t kOnePacketBytes = 1398;

struct FeatureCodecBenchOptions {
  double link_mbps = 25;  // for the air-time figure
  // The ideal code length (bits) of a map under the codec's own tables (a learned codec's
  // IdealBits): with it, the rANS overhead against that bound. Empty: not reported.
  std::function<StatusOr<double>(const FeatureMap&)> ideal_bits;
  std::function<void(int done)> progress;
  std::vector<uint8_t>* first_message = nullptr;  // set to the first frame's bitstream
};

// Encodes and decodes every map (all of one shape): bytes mean / p50 / p95 / p99 / max,
// one_packet_share (messages of at most kOnePacketBytes),
// bits_per_element, ratio_vs_float32, encode_ms, decode_ms, air_time_ms_at_link
// [, rans_overhead_vs_ideal_pct]. kInvalidArgument for no maps; a codec's error as is.
StatusOr<nlohmann::json> BenchFeatureCodec(FeatureCodec& codec, const std::vector<const FeatureMap*>& maps,
                                           const FeatureCodecBenchOptions& options);

// `symbols` draws from 64 discretised Gaussians (the learned codec's table family, a realistic
// mix of small and large scales), coded with indexes: bits per symbol, overhead against the
// tables' bound and the true entropy, M symbols/s each way. kInternal if the round trip fails.
StatusOr<nlohmann::json> BenchRans(int symbols = 4 << 20, uint64_t seed = 1);

// Draco at `position_bits` on every sweep: points_mean, bytes_mean, bits_per_point,
// ratio_vs_float32_xyzi, encode_ms, decode_ms, error_mean_m / error_max_m (each decoded point
// to its nearest original), air_time_ms_at_link.
StatusOr<nlohmann::json> BenchDraco(const std::vector<const std::vector<LidarPoint>*>& sweeps, int position_bits, double link_mbps,
                                    const std::function<void(int done)>& progress = {});

// The whole of `v2v bench codec` on the caller's frames: every named feature codec, the rANS
// coder, Draco at each of draco_bits; the report docs/bench/codec.json holds (the caller adds
// what it knows of the frames' origin and the host).
struct NamedFeatureCodec {
  std::string name;
  FeatureCodec* codec = nullptr;
  std::function<StatusOr<double>(const FeatureMap&)> ideal_bits;  // as FeatureCodecBenchOptions
};
struct CodecSuiteOptions {
  double link_mbps = 25;
  std::vector<int> draco_bits{11, 14, 16};
  int rans_symbols = 4 << 20;
  std::string dump_dir;  // non-empty: each codec's first message as DIR/NAME.v2vb (for `v2v inspect`)
  std::function<void(const std::string& stage, int done, int total)> progress;
};
// Report keys: frames, z_shape, z_float32_bytes, link_mbps, feature_codecs.NAME, rans,
// draco.BITS_bits; with a codec named "learned" also learned_bytes_p99 and one_packet_share
// (its messages that fit one packet) — those of "learned_sparse" (the rate-targeted form, what
// a sender under the one-packet budget sends) where the suite has it. kInvalidArgument without maps or with maps and sweeps of different counts.
StatusOr<nlohmann::json> BenchCodecSuite(const std::vector<NamedFeatureCodec>& codecs, const std::vector<const FeatureMap*>& maps,
                                         const std::vector<const std::vector<LidarPoint>*>& sweeps, const CodecSuiteOptions& options);
// Markdown tables of such a report: feature codecs, the rANS line, Draco.
std::string CodecSuiteTable(const nlohmann::json& report);

}  // namespace v2v::compression
