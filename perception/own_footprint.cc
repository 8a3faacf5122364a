#include "perception/own_footprint.h"

#include <algorithm>
#include <cmath>

namespace v2v::perception {

bool OnOwnFootprint(const RotatedBox& own, const RotatedBox& box) {
  // Cheap reject first: every decoded candidate of every sweep passes through here.
  const double reach = 0.5 * (std::hypot(own.length, own.width) + std::hypot(box.length, box.width));
  if (!((box.center - own.center).norm() <= reach)) return false;
  return own.Contains(box.center) || IoU(own, box) > kOwnFootprintIou;
}

std::vector<ScoredDetection> DropOnOwnFootprint(std::vector<ScoredDetection> dets, const RotatedBox& own) {
  dets.erase(std::remove_if(dets.begin(), dets.end(), [&](const ScoredDetection& d) { return OnOwnFootprint(own, d.box); }),
             dets.end());
  return dets;
}

}  // namespace v2v::perception
