// Vehicle classes and their shapes: each vehicle is a union of boxes (body, cabin, cargo)
// so that LiDAR point patterns look like vehicles, not bricks.
//
// Parts are in the vehicle frame: x forward from the centre of the overall box, z up from
// the ground. The ground-truth box is the overall length x width x height; the parts lie
// inside it. Class ids are frozen (they go into labels and files).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/random.h"

namespace v2v::sim {

enum class VehicleClass : uint8_t { kCar = 0, kVan = 1, kTruck = 2, kBus = 3 };
const char* VehicleClassName(VehicleClass c);

struct VehiclePart {
  double x_center = 0.0;  // along the vehicle axis, from the overall box centre
  double length = 0.0;
  double width = 0.0;
  double z_min = 0.0;
  double z_max = 0.0;
};

struct VehicleShape {
  VehicleClass cls = VehicleClass::kCar;
  double length = 4.5;
  double width = 1.85;
  double height = 1.5;
  std::vector<VehiclePart> parts;
};

// Draws a shape of class `cls` with plausible size variation.
VehicleShape MakeVehicleShape(VehicleClass cls, Rng& rng);

}  // namespace v2v::sim
