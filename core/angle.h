// Angle helpers shared by every module that reasons about headings.
#pragma once

#include <cmath>

namespace v2v {

constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// Interpolates from a to b along the shorter arc; u in [0, 1].
inline double LerpAngle(double a, double b, double u) { return WrapAngle(a + u * WrapAngle(b - a)); }

inline double DegToRad(double d) { return d * kPi / 180.0; }
inline double RadToDeg(double r) { return r * 180.0 / kPi; }

}  // namespace v2v
