#include "sim/vehicle_shape.h"

namespace v2v::sim {

const char* VehicleClassName(VehicleClass c) {
  switch (c) {
    case VehicleClass::kCar: return "car";
    case VehicleClass::kVan: return "van";
    case VehicleClass::kTruck: return "truck";
    case VehicleClass::kBus: return "bus";
  }
  return "unknown";
}

VehicleShape MakeVehicleShape(VehicleClass cls, Rng& rng) {
  VehicleShape s;
  s.cls = cls;
  switch (cls) {
    case VehicleClass::kCar: {
      s.length = rng.Uniform(4.0, 5.0);
      s.width = rng.Uniform(1.75, 1.95);
      s.height = rng.Uniform(1.4, 1.6);
      const double body_top = 0.62 * s.height;
      // Body between the wheels' ground clearance and the belt line; cabin (glasshouse)
      // narrower and shorter, set slightly back.
      s.parts.push_back({0.0, s.length, s.width, 0.25, body_top});
      s.parts.push_back({-0.1 * s.length, 0.52 * s.length, 0.9 * s.width, body_top, s.height});
      break;
    }
    case VehicleClass::kVan: {
      s.length = rng.Uniform(4.9, 5.6);
      s.width = rng.Uniform(1.95, 2.1);
      s.height = rng.Uniform(1.9, 2.3);
      // Short bonnet in front, tall box behind.
      s.parts.push_back({0.0, s.length, s.width, 0.3, 1.05});
      s.parts.push_back({-0.1 * s.length, 0.8 * s.length, s.width, 1.05, s.height});
      break;
    }
    case VehicleClass::kTruck: {
      s.length = rng.Uniform(8.0, 10.5);
      s.width = rng.Uniform(2.4, 2.55);
      s.height = rng.Uniform(3.2, 3.8);
      const double cab = 2.3;
      // Cab at the front, a gap, then the cargo box on a chassis.
      s.parts.push_back({s.length / 2 - cab / 2, cab, s.width, 0.5, 0.85 * s.height});
      const double cargo = s.length - cab - 0.3;
      s.parts.push_back({-s.length / 2 + cargo / 2, cargo, s.width, 0.9, s.height});
      s.parts.push_back({0.0, s.length, 0.8 * s.width, 0.5, 0.9});  // chassis
      break;
    }
    case VehicleClass::kBus: {
      s.length = rng.Uniform(11.0, 12.5);
      s.width = rng.Uniform(2.5, 2.55);
      s.height = rng.Uniform(3.0, 3.3);
      s.parts.push_back({0.0, s.length, s.width, 0.35, 0.95 * s.height});
      s.parts.push_back({-0.05 * s.length, 0.85 * s.length, 0.85 * s.width, 0.95 * s.height, s.height});  // roof units
      break;
    }
  }
  return s;
}

}  // namespace v2v::sim
