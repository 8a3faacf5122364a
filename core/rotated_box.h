// RotatedBox: an oriented rectangle in the ground plane, the BEV shape of every object,
// with exact intersection-over-union.
//
// `length` runs along `heading`, `width` across it. IoU is computed exactly: the
// intersection of two convex quadrilaterals is clipped (Sutherland–Hodgman) and its area
// taken by the shoelace formula, so rotated boxes get the true value, not an axis-aligned
// approximation. Degenerate boxes (zero or negative extent) have area 0 and IoU 0.
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/se2.h"

namespace v2v {

struct RotatedBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 0.0;  // along heading
  double width = 0.0;   // across heading
  double heading = 0.0;

  double Area() const { return (length > 0 && width > 0) ? length * width : 0.0; }
  // Corners counter-clockwise, starting at front-right (+l/2, -w/2 in the box frame).
  std::array<Eigen::Vector2d, 4> Corners() const;
  // The box expressed in another frame: returns T * this.
  RotatedBox Transformed(const Se2& t) const;
  bool Contains(const Eigen::Vector2d& p) const;
};

// True when the two boxes' interiors or boundaries touch (separating-axis test; fast).
bool BoxesOverlap(const RotatedBox& a, const RotatedBox& b);
// Exact area of the intersection.
double IntersectionArea(const RotatedBox& a, const RotatedBox& b);
// Exact IoU in [0, 1]; 0 when either box is degenerate.
double IoU(const RotatedBox& a, const RotatedBox& b);

// A 3D box: an oriented footprint extruded between z_min and z_max (vertical sides).
struct OrientedBox3 {
  RotatedBox footprint;
  double z_min = 0.0;
  double z_max = 0.0;
};

}  // namespace v2v
