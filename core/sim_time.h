// Sim time: the one clock of the system (DESIGN.md "Runtime principles").
//
// SimTime is an instant and SimDuration a span, both int64 nanoseconds, so that times
// round-trip exactly through the wire and through JSON. Snippet time 0 is the first frame.
#pragma once

#include <cmath>
#include <cstdint>

namespace v2v {

class SimDuration {
 public:
  constexpr SimDuration() = default;
  static constexpr SimDuration Nanoseconds(int64_t ns) { return SimDuration(ns); }
  static constexpr SimDuration Milliseconds(int64_t ms) { return SimDuration(ms * 1'000'000); }
  // Rounds to the nearest nanosecond.
  static SimDuration Seconds(double s) { return SimDuration(static_cast<int64_t>(std::llround(s * 1e9))); }

  constexpr int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr SimDuration operator+(SimDuration o) const { return SimDuration(ns_ + o.ns_); }
  constexpr SimDuration operator-(SimDuration o) const { return SimDuration(ns_ - o.ns_); }
  constexpr SimDuration operator-() const { return SimDuration(-ns_); }
  constexpr SimDuration operator*(int64_t k) const { return SimDuration(ns_ * k); }
  constexpr bool operator==(SimDuration o) const { return ns_ == o.ns_; }
  constexpr bool operator!=(SimDuration o) const { return ns_ != o.ns_; }
  constexpr bool operator<(SimDuration o) const { return ns_ < o.ns_; }
  constexpr bool operator<=(SimDuration o) const { return ns_ <= o.ns_; }
  constexpr bool operator>(SimDuration o) const { return ns_ > o.ns_; }
  constexpr bool operator>=(SimDuration o) const { return ns_ >= o.ns_; }

 private:
  constexpr explicit SimDuration(int64_t ns) : ns_(ns) {}
  int64_t ns_ = 0;
};

class SimTime {
 public:
  constexpr SimTime() = default;
  static constexpr SimTime FromNanoseconds(int64_t ns) { return SimTime(ns); }
  static SimTime FromSeconds(double s) { return SimTime(static_cast<int64_t>(std::llround(s * 1e9))); }

  constexpr int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr SimTime operator+(SimDuration d) const { return SimTime(ns_ + d.ns()); }
  constexpr SimTime operator-(SimDuration d) const { return SimTime(ns_ - d.ns()); }
  constexpr SimDuration operator-(SimTime o) const { return SimDuration::Nanoseconds(ns_ - o.ns_); }
  constexpr bool operator==(SimTime o) const { return ns_ == o.ns_; }
  constexpr bool operator!=(SimTime o) const { return ns_ != o.ns_; }
  constexpr bool operator<(SimTime o) const { return ns_ < o.ns_; }
  constexpr bool operator<=(SimTime o) const { return ns_ <= o.ns_; }
  constexpr bool operator>(SimTime o) const { return ns_ > o.ns_; }
  constexpr bool operator>=(SimTime o) const { return ns_ >= o.ns_; }

 private:
  constexpr explicit SimTime(int64_t ns) : ns_(ns) {}
  int64_t ns_ = 0;
};

}  // namespace v2v
