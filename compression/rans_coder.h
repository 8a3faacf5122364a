// rANS entropy coder that codes integers against externally supplied per-symbol CDF tables
// (the learned codec's factorised and Gaussian-conditional models). Written here because no
// Debian library codes against caller-supplied CDFs: zstd, htscodecs, Draco's ANS and PCL's
// range coders all build their own models.
//
// Coder: 64-bit state, 32-bit renormalisation words, 16-bit probability precision (the
// "rans64" construction of Duda / Giesen). Encoding runs backwards over the buffered symbols
// so the decoder reads forwards. Stream layout: 8-byte final encoder state, then 32-bit words,
// all little-endian.
//
// Alphabet: a table covers values offset .. offset + n - 2; its last symbol (n - 1) is the
// escape. A value outside the range is coded as the escape followed by a bypass-coded
// zig-zag magnitude (a nibble count, then 4-bit nibbles at uniform probability, shortest
// form only), so any int32 can be coded with any table and every value has one code.
//
// Safety: the decoder never reads outside its input, decodes exactly the number of values it
// is asked for, and reports truncation, trailing data, a bad initial state or a final state
// that does not match the encoder's start state (most corruptions) as errors.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/status.h"

namespace v2v::compression {

inline constexpr int kRansPrecisionBits = 16;
inline constexpr uint32_t kRansTotal = 1u << kRansPrecisionBits;

// One quantised CDF. cdf has n + 1 entries: cdf[0] = 0, cdf[n] = kRansTotal, strictly
// increasing (every symbol, the escape included, has a frequency of at least 1).
struct CdfTable {
  std::vector<uint32_t> cdf;
  int32_t offset = 0;  // the value coded by symbol 0

  int Symbols() const { return static_cast<int>(cdf.size()) - 1; }
  // Checks the invariants above (tables read from files are validated before use).
  Status Validate() const;
};

// Quantises a probability mass function over the in-range values (pmf[k] is the
// probability of value offset + k) to a table; the escape gets the mass the pmf leaves out
// (at least one count). pmf entries must be finite and >= 0, at least one > 0; at most
// 4095 values.
StatusOr<CdfTable> MakeCdfTable(const std::vector<double>& pmf, int32_t offset);

// Ideal code length, in bits, of `value` under `table` (escape payload included), i.e. what
// an ideal coder would spend: -log2(freq / total) plus the bypass bits.
double IdealBits(int32_t value, const CdfTable& table);

class RansEncoder {
 public:
  // Queues one value coded with `table` (the table must outlive Finish()).
  void Put(int32_t value, const CdfTable& table);
  // Codes every queued value and returns the stream; the encoder is empty afterwards.
  std::vector<uint8_t> Finish();
  size_t Queued() const { return ops_.size(); }

 private:
  struct Op {
    uint32_t start, freq;
  };
  void PutRaw(uint32_t start, uint32_t freq) { ops_.push_back({start, freq}); }
  std::vector<Op> ops_;
};

class RansDecoder {
 public:
  // `data` must outlive the decoder. Errors surface from Get/Finish.
  RansDecoder(const uint8_t* data, size_t size);
  // Decodes the next value with `table`. After the first error every call fails.
  StatusOr<int32_t> Get(const CdfTable& table);
  // Get without a StatusOr per value (the batch decoder's loop): false on an error, which
  // Finish() then reports.
  bool Next(const CdfTable& table, int32_t* value);
  // Succeeds when the stream was consumed exactly and ended in the encoder's start state.
  Status Finish() const;

 private:
  bool Renormalise();
  bool GetRaw(uint32_t bits, uint32_t* out);
  bool Escape(const CdfTable& table, int32_t* value);  // the escape's bypass-coded payload

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  uint64_t state_ = 0;
  Status error_;
};

// The longest stream Finish() returns for `values` values that lie within 2^15 of their
// table's range (the learned codec's latents, clamped to +-2^14): each costs at most 16 bits
// of symbol (every frequency is >= 1 of 2^16), 4 of nibble count and 4 nibbles of escape,
// 36 bits, plus the coder's rounding (< 1e-4 bits a value); 5 bytes a value, the 8-byte
// state and one spare word. tests/compression/rans_coder_test.cc codes the worst case.
inline constexpr size_t RansMaxStreamBytes(size_t values) { return 16 + 5 * values; }

// Batch forms: value k is coded with tables[indexes[k]]. Index out of range is an error.
StatusOr<std::vector<uint8_t>> EncodeWithIndexes(const std::vector<int32_t>& values, const std::vector<int32_t>& indexes,
                                                 const std::vector<CdfTable>& tables);
Status DecodeWithIndexes(const uint8_t* data, size_t size, const std::vector<int32_t>& indexes,
                         const std::vector<CdfTable>& tables, std::vector<int32_t>* values);

}  // namespace v2v::compression
