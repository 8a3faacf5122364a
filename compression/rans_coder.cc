#include "compression/rans_coder.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace v2v::compression {
namespace {

constexpr uint64_t kStateLow = 1ull << 31;  // state lives in [kStateLow, kStateLow << 32)
constexpr int kMaxSymbols = 4096;
constexpr uint32_t kBypassBits = 4;
constexpr uint32_t kMaxNibbles = 9;  // |value - offset| < 2^33, zig-zagged: < 2^34 < 16^9

// Escape payload: zig-zag distance past the table's range (values below map to odd, above
// to even numbers), so small excursions cost few nibbles.
uint64_t EscapeMagnitude(int64_t index, int64_t in_range) {
  if (index < 0) return static_cast<uint64_t>((-index - 1) * 2 + 1);
  return static_cast<uint64_t>((index - in_range) * 2);
}

uint32_t NibblesFor(uint64_t m) {
  uint32_t n = 1;
  while (n < kMaxNibbles && (m >> (n * kBypassBits)) != 0) ++n;
  return n;
}

}  // namespace

Status CdfTable::Validate() const {
  if (cdf.size() < 2 || cdf.size() > static_cast<size_t>(kMaxSymbols) + 1)
    return InvalidArgumentError("CDF table must have 2.." + std::to_string(kMaxSymbols + 1) + " entries, has " +
                                std::to_string(cdf.size()));
  if (cdf.front() != 0 || cdf.back() != kRansTotal) return InvalidArgumentError("CDF table must span 0..65536");
  for (size_t i = 1; i < cdf.size(); ++i)
    if (cdf[i] <= cdf[i - 1]) return InvalidArgumentError("CDF table is not strictly increasing at " + std::to_string(i));
  const int64_t last = static_cast<int64_t>(offset) + static_cast<int64_t>(cdf.size()) - 2;
  if (last > INT32_MAX) return InvalidArgumentError("CDF table range overflows int32");
  return Status::Ok();
}

StatusOr<CdfTable> MakeCdfTable(const std::vector<double>& pmf, int32_t offset) {
  const int n_in = static_cast<int>(pmf.size());
  if (n_in < 1 || n_in > kMaxSymbols - 1)
    return InvalidArgumentError("pmf must have 1.." + std::to_string(kMaxSymbols - 1) + " values");
  double sum = 0;
  for (double p : pmf) {
    if (!std::isfinite(p) || p < 0) return InvalidArgumentError("pmf entries must be finite and >= 0");
    sum += p;
  }
  if (sum <= 0) return InvalidArgumentError("pmf has no mass");
  const double tail = std::max(0.0, 1.0 - sum);
  const double norm = std::max(1.0, sum);  // a pmf summing past 1 is renormalised
  const int n = n_in + 1;
  // Every symbol gets >= 1 count; the rest is shared in proportion to probability.
  std::vector<int64_t> freq(n, 1);
  const int64_t spare = static_cast<int64_t>(kRansTotal) - n;
  int64_t used = 0;
  for (int k = 0; k < n; ++k) {
    const double p = (k < n_in ? pmf[k] : tail) / norm;
    const int64_t extra = static_cast<int64_t>(std::floor(p * static_cast<double>(spare)));
    freq[k] += extra;
    used += extra;
  }
  // Rounding left a remainder; give it to the most probable symbols, one count each.
  int64_t left = spare - used;
  if (left > 0) {
    std::vector<int> order(n);
    for (int k = 0; k < n; ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return freq[a] > freq[b]; });
    for (int i = 0; left > 0; i = (i + 1) % n, --left) ++freq[order[i]];
  }
  CdfTable t;
  t.offset = offset;
  t.cdf.resize(n + 1);
  t.cdf[0] = 0;
  for (int k = 0; k < n; ++k) t.cdf[k + 1] = t.cdf[k] + static_cast<uint32_t>(freq[k]);
  V2V_RETURN_IF_ERROR(t.Validate());
  return t;
}

double IdealBits(int32_t value, const CdfTable& t) {
  const int n = t.Symbols();
  const int64_t index = static_cast<int64_t>(value) - t.offset;
  auto bits = [&](int s) { return -std::log2(static_cast<double>(t.cdf[s + 1] - t.cdf[s]) / kRansTotal); };
  if (index >= 0 && index < n - 1) return bits(static_cast<int>(index));
  const uint64_t m = EscapeMagnitude(index, n - 1);
  return bits(n - 1) + kBypassBits * (1 + NibblesFor(m));
}

void RansEncoder::Put(int32_t value, const CdfTable& t) {
  const int n = t.Symbols();
  const int64_t index = static_cast<int64_t>(value) - t.offset;
  if (index >= 0 && index < n - 1) {
    PutRaw(t.cdf[index], t.cdf[index + 1] - t.cdf[index]);
    return;
  }
  PutRaw(t.cdf[n - 1], t.cdf[n] - t.cdf[n - 1]);
  const uint64_t m = EscapeMagnitude(index, n - 1);
  const uint32_t nibbles = NibblesFor(m);
  constexpr uint32_t kNibbleFreq = kRansTotal >> kBypassBits;
  PutRaw((nibbles - 1) * kNibbleFreq, kNibbleFreq);
  for (uint32_t i = 0; i < nibbles; ++i)
    PutRaw(static_cast<uint32_t>((m >> (i * kBypassBits)) & 0xF) * kNibbleFreq, kNibbleFreq);
}

std::vector<uint8_t> RansEncoder::Finish() {
  std::vector<uint32_t> words;  // emitted in reverse order
  words.reserve(ops_.size() / 4 + 4);
  uint64_t x = kStateLow;
  for (size_t i = ops_.size(); i-- > 0;) {
    const Op& op = ops_[i];
    const uint64_t x_max = ((kStateLow >> kRansPrecisionBits) << 32) * op.freq;
    if (x >= x_max) {
      words.push_back(static_cast<uint32_t>(x));
      x >>= 32;
    }
    x = ((x / op.freq) << kRansPrecisionBits) + (x % op.freq) + op.start;
  }
  ops_.clear();
  std::vector<uint8_t> out(8 + 4 * words.size());
  for (int b = 0; b < 8; ++b) out[b] = static_cast<uint8_t>(x >> (8 * b));
  size_t p = 8;
  for (size_t i = words.size(); i-- > 0; p += 4)
    for (int b = 0; b < 4; ++b) out[p + b] = static_cast<uint8_t>(words[i] >> (8 * b));
  return out;
}

RansDecoder::RansDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
  if (size_ < 8 || (size_ - 8) % 4 != 0) {
    error_ = DataLossError("rANS stream of " + std::to_string(size_) + " bytes is not 8 + 4k bytes long");
    return;
  }
  for (int b = 0; b < 8; ++b) state_ |= static_cast<uint64_t>(data_[b]) << (8 * b);
  pos_ = 8;
  if (state_ < kStateLow || (state_ >> 32) >= kStateLow) error_ = DataLossError("rANS stream has an invalid initial state");
}

bool RansDecoder::Renormalise() {
  if (state_ >= kStateLow) return true;
  if (pos_ + 4 > size_) {
    error_ = DataLossError("rANS stream is truncated");
    return false;
  }
  uint32_t w = 0;
  for (int b = 0; b < 4; ++b) w |= static_cast<uint32_t>(data_[pos_ + b]) << (8 * b);
  pos_ += 4;
  state_ = (state_ << 32) | w;
  return true;
}

bool RansDecoder::GetRaw(uint32_t bits, uint32_t* out) {
  // Uniform symbol of `bits` bits at the coder's precision.
  const uint32_t shift = kRansPrecisionBits - bits;
  const uint32_t slot = static_cast<uint32_t>(state_ & (kRansTotal - 1));
  const uint32_t s = slot >> shift;
  const uint32_t freq = 1u << shift;
  state_ = freq * (state_ >> kRansPrecisionBits) + slot - (s << shift);
  *out = s;
  return Renormalise();
}

StatusOr<int32_t> RansDecoder::Get(const CdfTable& t) {
  int32_t value = 0;
  if (!Next(t, &value)) return error_;
  return value;
}

bool RansDecoder::Next(const CdfTable& t, int32_t* value) {
  if (!error_.ok()) return false;
  const uint32_t slot = static_cast<uint32_t>(state_ & (kRansTotal - 1));
  // The symbol s with cdf[s] <= slot < cdf[s + 1]. Value 0's symbol is tried first: the
  // learned codec's latents are mostly 0 (~0.7 bits a value), so most values decode without
  // a search; otherwise a binary search on the side of it the slot lies.
  const uint32_t* cdf = t.cdf.data();
  const int n = t.Symbols();
  const int guess = std::clamp(-t.offset, 0, n - 1);
  int s = guess;
  if (slot < cdf[guess]) {
    s = static_cast<int>(std::upper_bound(cdf + 1, cdf + guess + 1, slot) - cdf) - 1;
  } else if (slot >= cdf[guess + 1]) {
    s = static_cast<int>(std::upper_bound(cdf + guess + 2, cdf + n + 1, slot) - cdf) - 1;
  }
  const uint32_t start = cdf[s], freq = cdf[s + 1] - cdf[s];
  state_ = freq * (state_ >> kRansPrecisionBits) + slot - start;
  if (!Renormalise()) return false;
  if (s < n - 1) {
    *value = static_cast<int32_t>(t.offset + s);
    return true;
  }
  return Escape(t, value);
}

bool RansDecoder::Escape(const CdfTable& t, int32_t* value) {
  uint32_t nibbles_minus_1 = 0;
  if (!GetRaw(kBypassBits, &nibbles_minus_1)) return false;
  if (nibbles_minus_1 >= kMaxNibbles) {
    error_ = DataLossError("rANS escape has an invalid length");
    return false;
  }
  uint64_t m = 0;
  for (uint32_t i = 0; i <= nibbles_minus_1; ++i) {
    uint32_t nib = 0;
    if (!GetRaw(kBypassBits, &nib)) return false;
    m |= static_cast<uint64_t>(nib) << (i * kBypassBits);
  }
  // Only the shortest nibble count is valid, so every value has exactly one code.
  if (NibblesFor(m) != nibbles_minus_1 + 1) {
    error_ = DataLossError("rANS escape is not canonical");
    return false;
  }
  const int64_t in_range = t.Symbols() - 1;
  const int64_t index = (m & 1) ? -static_cast<int64_t>((m - 1) / 2) - 1 : static_cast<int64_t>(m / 2) + in_range;
  const int64_t v = index + t.offset;
  if (v < INT32_MIN || v > INT32_MAX) {
    error_ = DataLossError("rANS escape value overflows int32");
    return false;
  }
  *value = static_cast<int32_t>(v);
  return true;
}

Status RansDecoder::Finish() const {
  if (!error_.ok()) return error_;
  if (pos_ != size_) return DataLossError("rANS stream has " + std::to_string(size_ - pos_) + " trailing bytes");
  if (state_ != kStateLow) return DataLossError("rANS stream is corrupted (final state mismatch)");
  return Status::Ok();
}

StatusOr<std::vector<uint8_t>> EncodeWithIndexes(const std::vector<int32_t>& values, const std::vector<int32_t>& indexes,
                                                 const std::vector<CdfTable>& tables) {
  if (values.size() != indexes.size()) return InvalidArgumentError("values and indexes differ in length");
  RansEncoder enc;
  for (size_t k = 0; k < values.size(); ++k) {
    if (indexes[k] < 0 || static_cast<size_t>(indexes[k]) >= tables.size())
      return InvalidArgumentError("table index " + std::to_string(indexes[k]) + " out of range");
    enc.Put(values[k], tables[indexes[k]]);
  }
  return enc.Finish();
}

Status DecodeWithIndexes(const uint8_t* data, size_t size, const std::vector<int32_t>& indexes,
                         const std::vector<CdfTable>& tables, std::vector<int32_t>* values) {
  RansDecoder dec(data, size);
  values->resize(indexes.size());
  for (size_t k = 0; k < indexes.size(); ++k) {
    if (indexes[k] < 0 || static_cast<size_t>(indexes[k]) >= tables.size())
      return InvalidArgumentError("table index " + std::to_string(indexes[k]) + " out of range");
    if (!dec.Next(tables[static_cast<size_t>(indexes[k])], &(*values)[k])) return dec.Finish();  // Finish reports the error
  }
  return dec.Finish();
}

}  // namespace v2v::compression
