#include "compression/codec_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_map>

#include "compression/bitstream_container.h"
#include "compression/rans_coder.h"
#include "core/stats.h"

namespace v2v::compression {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// Nearest original point of each decoded point (voxel hash; decoded points are near originals).
class PointIndex {
 public:
  PointIndex(const std::vector<LidarPoint>& pts, double cell) : pts_(pts), cell_(cell) {
    for (size_t i = 0; i < pts.size(); ++i) map_[Key(pts[i], 0, 0, 0)].push_back(static_cast<int>(i));
  }
  double Nearest(const LidarPoint& q) const {
    double best = 1e18;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          auto it = map_.find(Key(q, a, b, c));
          if (it == map_.end()) continue;
          for (int i : it->second) {
            const LidarPoint& p = pts_[static_cast<size_t>(i)];
            best = std::min<double>(best, std::hypot(p.x - q.x, p.y - q.y, p.z - q.z));
          }
        }
    return best;
  }

 private:
  int64_t Key(const LidarPoint& p, int a, int b, int c) const {
    const int64_t x = static_cast<int64_t>(std::floor(p.x / cell_)) + a, y = static_cast<int64_t>(std::floor(p.y / cell_)) + b,
                  z = static_cast<int64_t>(std::floor(p.z / cell_)) + c;
    return (x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42);
  }
  const std::vector<LidarPoint>& pts_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> map_;
};

}  // namespace

StatusOr<nlohmann::json> BenchFeatureCodec(FeatureCodec& codec, const std::vector<const FeatureMap*>& maps,
                                           const FeatureCodecBenchOptions& o) {
  if (maps.empty()) return InvalidArgumentError("codec bench: no feature maps");
  std::vector<double> bytes, enc_ms, dec_ms, ideal_bits;
  for (size_t k = 0; k < maps.size(); ++k) {
    const auto t0 = Clock::now();
    V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> b, codec.Encode(*maps[k]));
    const auto t1 = Clock::now();
    V2V_ASSIGN_OR_RETURN(FeatureMap back, codec.Decode(b.data(), b.size()));
    const auto t2 = Clock::now();
    (void)back;
    if (k == 0 && o.first_message) *o.first_message = b;
    bytes.push_back(static_cast<double>(b.size()));
    enc_ms.push_back(Ms(t0, t1));
    dec_ms.push_back(Ms(t1, t2));
    if (o.ideal_bits) {
      V2V_ASSIGN_OR_RETURN(double bits, o.ideal_bits(*maps[k]));
      ideal_bits.push_back(bits);
    }
    if (o.progress) o.progress(static_cast<int>(k) + 1);
  }
  const double elements = static_cast<double>(maps[0]->Elements());
  const double mean = Mean(bytes);
  nlohmann::json j = {{"bytes_mean", mean},
                      {"bytes_p50", Quantile(bytes, 0.5)},
                      {"bytes_p95", Quantile(bytes, 0.95)},
                      {"bytes_max", Quantile(bytes, 1.0)},
                      {"bits_per_element", 8 * mean / elements},
                      {"ratio_vs_float32", 4.0 * elements / mean},
                      {"encode_ms", Mean(enc_ms)},
                      {"decode_ms", Mean(dec_ms)},
                      {"air_time_ms_at_link", 8 * mean / (o.link_mbps * 1e3)}};
  if (!ideal_bits.empty()) {
    double ideal = 0, actual = 0;
    for (size_t i = 0; i < bytes.size(); ++i) ideal += ideal_bits[i], actual += 8 * (bytes[i] - kContainerHeaderBytes);
    j["rans_overhead_vs_ideal_pct"] = 100 * (actual / ideal - 1);
  }
  return j;
}

StatusOr<nlohmann::json> BenchRans(int symbols, uint64_t seed) {
  if (symbols < 1) return InvalidArgumentError("rANS bench: no symbols");
  std::vector<CdfTable> tables;
  std::vector<std::vector<double>> pmfs;
  for (int i = 0; i < 64; ++i) {
    const double s = 0.11 * std::pow(64 / 0.11, i / 63.0);
    const int r = static_cast<int>(std::ceil(6.5 * s)) + 1;
    std::vector<double> p(static_cast<size_t>(2 * r + 1));
    for (int k = -r; k <= r; ++k)
      p[static_cast<size_t>(k + r)] = 0.5 * (std::erfc(-(k + 0.5) / (s * M_SQRT2)) - std::erfc(-(k - 0.5) / (s * M_SQRT2)));
    pmfs.push_back(p);
    V2V_ASSIGN_OR_RETURN(CdfTable t, MakeCdfTable(p, -r));
    tables.push_back(std::move(t));
  }
  std::mt19937_64 rng(seed);
  std::vector<int32_t> v(static_cast<size_t>(symbols)), idx(static_cast<size_t>(symbols));
  double ideal = 0, entropy = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    idx[k] = static_cast<int32_t>(std::min<uint64_t>(63, (rng() % 4096) < 3000 ? rng() % 8 : rng() % 64));
    const std::vector<double>& pmf = pmfs[static_cast<size_t>(idx[k])];
    std::discrete_distribution<int> d(pmf.begin(), pmf.end());
    const CdfTable& t = tables[static_cast<size_t>(idx[k])];
    v[k] = d(rng) + t.offset;
    ideal += IdealBits(v[k], t);
    entropy += -std::log2(std::max(1e-300, pmf[static_cast<size_t>(v[k] - t.offset)]));
  }
  const auto t0 = Clock::now();
  V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodeWithIndexes(v, idx, tables));
  const auto t1 = Clock::now();
  std::vector<int32_t> out;
  V2V_RETURN_IF_ERROR(DecodeWithIndexes(bytes.data(), bytes.size(), idx, tables, &out));
  const auto t2 = Clock::now();
  if (out != v) return InternalError("rANS bench: the round trip changed the symbols");
  const double n = static_cast<double>(symbols), bits = 8.0 * static_cast<double>(bytes.size());
  return nlohmann::json{{"symbols", symbols},
                        {"bytes", bytes.size()},
                        {"bits_per_symbol", bits / n},
                        {"overhead_vs_table_bound_pct", 100 * (bits / ideal - 1)},
                        {"overhead_vs_true_entropy_pct", 100 * (bits / entropy - 1)},
                        {"encode_msymbols_per_s", n / Ms(t0, t1) / 1e3},
                        {"decode_msymbols_per_s", n / Ms(t1, t2) / 1e3},
                        {"encode_mb_per_s_int32", 4.0 * n / Ms(t0, t1) / 1e3},
                        {"decode_mb_per_s_int32", 4.0 * n / Ms(t1, t2) / 1e3}};
}

StatusOr<nlohmann::json> BenchDraco(const std::vector<const std::vector<LidarPoint>*>& sweeps, int position_bits, double link_mbps,
                                    const std::function<void(int done)>& progress) {
  if (sweeps.empty()) return InvalidArgumentError("Draco bench: no sweeps");
  std::vector<double> bytes, enc, dec, err_mean, err_max, points;
  DracoOptions o;
  o.position_bits = position_bits;
  for (size_t k = 0; k < sweeps.size(); ++k) {
    const std::vector<LidarPoint>& sweep = *sweeps[k];
    const auto t0 = Clock::now();
    V2V_ASSIGN_OR_RETURN(std::vector<uint8_t> b, EncodeLidarDraco(sweep, o));
    const auto t1 = Clock::now();
    V2V_ASSIGN_OR_RETURN(std::vector<LidarPoint> back, DecodeLidarDraco(b.data(), b.size()));
    const auto t2 = Clock::now();
    bytes.push_back(static_cast<double>(b.size()));
    enc.push_back(Ms(t0, t1));
    dec.push_back(Ms(t1, t2));
    points.push_back(static_cast<double>(sweep.size()));
    const PointIndex index(sweep, 0.5);
    double sum = 0, mx = 0;
    for (const LidarPoint& q : back) {
      const double e = index.Nearest(q);
      sum += e;
      mx = std::max(mx, e);
    }
    err_mean.push_back(back.empty() ? 0 : sum / static_cast<double>(back.size()));
    err_max.push_back(mx);
    if (progress) progress(static_cast<int>(k) + 1);
  }
  const double pts = Mean(points), mb = Mean(bytes);
  return nlohmann::json{{"points_mean", pts},
                        {"bytes_mean", mb},
                        {"bits_per_point", 8 * mb / pts},
                        {"ratio_vs_float32_xyzi", 16 * pts / mb},
                        {"encode_ms", Mean(enc)},
                        {"decode_ms", Mean(dec)},
                        {"error_mean_m", Mean(err_mean)},
                        {"error_max_m", Quantile(err_max, 1.0)},
                        {"air_time_ms_at_link", 8 * mb / (link_mbps * 1e3)}};
}

}  // namespace v2v::compression
