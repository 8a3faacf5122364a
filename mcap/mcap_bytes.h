// Little-endian field encoding for MCAP records (mcap_format.h): appending to a byte string
// when writing, and a bounds-checked cursor when reading (every read says whether it fit, so
// a malformed file is an error, never an out-of-bounds read).
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>

namespace v2v::mcap {

template <typename T>
void PutInt(std::string& out, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xFF));
}
inline void PutString(std::string& out, const std::string& s) {
  PutInt<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out += s;
}
// <opcode><uint64 length><content>
inline void PutRecord(std::string& out, uint8_t op, const std::string& content) {
  out.push_back(static_cast<char>(op));
  PutInt<uint64_t>(out, content.size());
  out += content;
}

class Cursor {
 public:
  Cursor(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  const uint8_t* here() const { return p_; }
  template <typename T>
  bool Int(T* v) {
    if (left() < sizeof(T)) return false;
    uint64_t x = 0;
    for (size_t i = 0; i < sizeof(T); ++i) x |= static_cast<uint64_t>(p_[i]) << (8 * i);
    *v = static_cast<T>(x);
    p_ += sizeof(T);
    return true;
  }
  bool Bytes(size_t n, std::string* out) {
    if (left() < n) return false;
    out->assign(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return true;
  }
  bool Skip(size_t n) {
    if (left() < n) return false;
    p_ += n;
    return true;
  }
  bool String(std::string* out) {
    uint32_t n = 0;
    return Int(&n) && Bytes(n, out);
  }
  bool StringMap(std::map<std::string, std::string>* out) {
    uint32_t n = 0;
    if (!Int(&n) || left() < n) return false;
    Cursor c(p_, n);
    p_ += n;
    while (c.left() > 0) {
      std::string k, v;
      if (!c.String(&k) || !c.String(&v)) return false;
      (*out)[k] = v;
    }
    return true;
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
};

}  // namespace v2v::mcap
