#include "compression/codec_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>
#include <unordered_map>

#include "compression/bitstream_container.h"
#include "compression/rans_coder.h"
#include "core/atomic_file.h"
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
                      {"bytes_p99", Quantile(bytes, 0.99)},
                      {"bytes_max", Quantile(bytes, 1.0)},
                      {"one_packet_share", static_cast<double>(std::count_if(bytes.begin(), bytes.end(), [](double b) {
                                             return b <= static_cast<double>(kOnePacketBytes);
                                           })) / static_cast<double>(bytes.size())},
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

StatusOr<nlohmann::json> BenchCodecSuite(const std::vector<NamedFeatureCodec>& codecs, const std::vector<const FeatureMap*>& maps,
                                         const std::vector<const std::vector<LidarPoint>*>& sweeps, const CodecSuiteOptions& o) {
  if (maps.empty() || maps.size() != sweeps.size()) return InvalidArgumentError("codec suite: needs one sweep per feature map, at least one");
  const int n = static_cast<int>(maps.size());
  nlohmann::json j;
  j["frames"] = maps.size();
  j["z_shape"] = {maps[0]->channels, maps[0]->height, maps[0]->width};
  j["z_float32_bytes"] = 4 * maps[0]->Elements();
  j["link_mbps"] = o.link_mbps;
  for (const NamedFeatureCodec& c : codecs) {
    FeatureCodecBenchOptions fo;
    fo.link_mbps = o.link_mbps;
    fo.ideal_bits = c.ideal_bits;
    const std::string stage = "codec " + c.name;
    if (o.progress) fo.progress = [&](int done) { o.progress(stage, done, n); };
    std::vector<uint8_t> first;
    if (!o.dump_dir.empty()) fo.first_message = &first;
    V2V_ASSIGN_OR_RETURN(j["feature_codecs"][c.name], BenchFeatureCodec(*c.codec, maps, fo));
    if (!o.dump_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(o.dump_dir, ec);
      V2V_RETURN_IF_ERROR(WriteFileAtomically(o.dump_dir + "/" + c.name + ".v2vb", std::string(first.begin(), first.end())));
    }
  }
  for (const char* name : {"learned_sparse", "learned"})
    if (j["feature_codecs"].contains(name)) {
      j["learned_bytes_p99"] = j["feature_codecs"][name]["bytes_p99"];
      j["one_packet_share"] = j["feature_codecs"][name]["one_packet_share"];
      break;
    }
  V2V_ASSIGN_OR_RETURN(j["rans"], BenchRans(o.rans_symbols));
  for (int bits : o.draco_bits) {
    const std::string stage = "draco " + std::to_string(bits) + " bits";
    V2V_ASSIGN_OR_RETURN(j["draco"][std::to_string(bits) + "_bits"],
                         BenchDraco(sweeps, bits, o.link_mbps, [&](int done) {
                           if (o.progress) o.progress(stage, done, n);
                         }));
  }
  return j;
}

std::string CodecSuiteTable(const nlohmann::json& j) {
  std::string t;
  char b[512];
  const auto num = [](const nlohmann::json& v, const char* key) { return v.contains(key) && v[key].is_number() ? v[key].get<double>() : 0.0; };
  std::snprintf(b, sizeof b, "feature codecs on %.0f frames (z %.0f bytes as float32), one core:\n", num(j, "frames"), num(j, "z_float32_bytes"));
  t += b;
  std::snprintf(b, sizeof b, "| codec | bytes/message (mean, p95, p99) | one packet (<= %zu B) | bits/element | ratio vs float32 | encode ms | decode ms | air time @%.0f Mbps |\n"
                "|---|---|---|---|---|---|---|---|\n", kOnePacketBytes, num(j, "link_mbps"));
  t += b;
  if (j.contains("feature_codecs"))
    for (const auto& [name, s] : j["feature_codecs"].items()) {
      std::snprintf(b, sizeof b, "| %s | %.0f, %.0f, %.0f | %.1f %% | %.4f | %.0fx | %.2f | %.2f | %.2f ms |\n", name.c_str(),
                    num(s, "bytes_mean"), num(s, "bytes_p95"), num(s, "bytes_p99"), 100 * num(s, "one_packet_share"),
                    num(s, "bits_per_element"), num(s, "ratio_vs_float32"), num(s, "encode_ms"), num(s, "decode_ms"),
                    num(s, "air_time_ms_at_link"));
      t += b;
    }
  if (j.contains("feature_codecs") && j["feature_codecs"].contains("learned")) {
    std::snprintf(b, sizeof b, "learned codec rANS streams vs ideal code length of their tables: %+.3f %%\n",
                  num(j["feature_codecs"]["learned"], "rans_overhead_vs_ideal_pct"));
    t += b;
  }
  if (j.contains("rans")) {
    const auto& r = j["rans"];
    std::snprintf(b, sizeof b, "rANS: %.1f M symbols/s encode, %.1f M symbols/s decode; %+.3f %% vs table bound, %+.3f %% vs true entropy\n",
                  num(r, "encode_msymbols_per_s"), num(r, "decode_msymbols_per_s"), num(r, "overhead_vs_table_bound_pct"),
                  num(r, "overhead_vs_true_entropy_pct"));
    t += b;
  }
  t += "| Draco bits | points | bytes | bits/point | ratio vs float32 xyzi | encode ms | decode ms | mean / max error |\n|---|---|---|---|---|---|---|---|\n";
  if (j.contains("draco"))
    for (const auto& [name, d] : j["draco"].items()) {
      std::snprintf(b, sizeof b, "| %s | %.0f | %.0f | %.2f | %.1fx | %.2f | %.2f | %.4f / %.4f m |\n", name.c_str(), num(d, "points_mean"),
                    num(d, "bytes_mean"), num(d, "bits_per_point"), num(d, "ratio_vs_float32_xyzi"), num(d, "encode_ms"), num(d, "decode_ms"),
                    num(d, "error_mean_m"), num(d, "error_max_m"));
      t += b;
    }
  return t;
}

}  // namespace v2v::compression
