#include "core/rotated_box.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace v2v {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double PolygonArea(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) a += Cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * std::abs(a);
}

// Clips `subject` to the half-plane left of the directed edge p->q (CCW clip polygon).
std::vector<Eigen::Vector2d> ClipByEdge(const std::vector<Eigen::Vector2d>& subject, const Eigen::Vector2d& p,
                                        const Eigen::Vector2d& q) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(subject.size() + 2);
  const Eigen::Vector2d e = q - p;
  for (size_t i = 0; i < subject.size(); ++i) {
    const Eigen::Vector2d& a = subject[i];
    const Eigen::Vector2d& b = subject[(i + 1) % subject.size()];
    const double da = Cross(e, a - p), db = Cross(e, b - p);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      const double u = da / (da - db);
      out.push_back(a + u * (b - a));
    }
  }
  return out;
}

}  // namespace

std::array<Eigen::Vector2d, 4> RotatedBox::Corners() const {
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::Vector2d ax(c * length / 2, s * length / 2), ay(-s * width / 2, c * width / 2);
  return {center + ax - ay, center + ax + ay, center - ax + ay, center - ax - ay};  // CCW
}

RotatedBox RotatedBox::Transformed(const Se2& t) const {
  RotatedBox b = *this;
  b.center = t * center;
  b.heading = WrapAngle(heading + t.heading());
  return b;
}

bool RotatedBox::Contains(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - center;
  const double c = std::cos(heading), s = std::sin(heading);
  return std::abs(c * d.x() + s * d.y()) <= length / 2 && std::abs(-s * d.x() + c * d.y()) <= width / 2;
}

bool BoxesOverlap(const RotatedBox& a, const RotatedBox& b) {
  if (a.Area() <= 0 || b.Area() <= 0) return false;
  const auto ca = a.Corners(), cb = b.Corners();
  for (const RotatedBox* box : {&a, &b}) {
    const double c = std::cos(box->heading), s = std::sin(box->heading);
    for (const Eigen::Vector2d& axis : {Eigen::Vector2d(c, s), Eigen::Vector2d(-s, c)}) {
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (int i = 0; i < 4; ++i) {
        const double pa = axis.dot(ca[i]), pb = axis.dot(cb[i]);
        amin = std::min(amin, pa), amax = std::max(amax, pa);
        bmin = std::min(bmin, pb), bmax = std::max(bmax, pb);
      }
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

double IntersectionArea(const RotatedBox& a, const RotatedBox& b) {
  if (!BoxesOverlap(a, b)) return 0.0;
  const auto ca = a.Corners(), cb = b.Corners();
  std::vector<Eigen::Vector2d> poly(ca.begin(), ca.end());
  for (int i = 0; i < 4 && !poly.empty(); ++i) poly = ClipByEdge(poly, cb[i], cb[(i + 1) % 4]);
  return poly.size() < 3 ? 0.0 : PolygonArea(poly);
}

double IoU(const RotatedBox& a, const RotatedBox& b) {
  const double inter = IntersectionArea(a, b);
  const double uni = a.Area() + b.Area() - inter;
  return uni > 0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

}  // namespace v2v
