#include "runtime/qos.h"

namespace v2v::runtime {

QosProfile SensorStreamQos() {
  QosProfile q;
  q.name = "sensor_stream";
  q.reliability = Reliability::kBestEffort;
  q.history_depth = 4;
  q.deadline_ns = 250'000'000;
  q.max_samples = 16;
  return q;
}

QosProfile ControlQos() {
  QosProfile q;
  q.name = "control";
  q.reliability = Reliability::kReliable;
  q.durability = Durability::kTransientLocal;
  q.history_depth = 8;
  q.max_samples = 64;
  return q;
}

QosProfile Ros2ObjectsQos() {
  QosProfile q;
  q.name = "ros2_objects";
  q.reliability = Reliability::kReliable;
  q.history_depth = 1;
  q.max_samples = 1;
  return q;
}

StatusOr<QosProfile> QosProfileByName(const std::string& name) {
  if (name == "sensor_stream") return SensorStreamQos();
  if (name == "control") return ControlQos();
  if (name == "ros2_objects") return Ros2ObjectsQos();
  if (name == "reliable_stream") {
    QosProfile q = SensorStreamQos();
    q.name = name;
    q.reliability = Reliability::kReliable;
    return q;
  }
  return NotFoundError("unknown QoS profile '" + name + "' (sensor_stream, control, reliable_stream, ros2_objects)");
}

}  // namespace v2v::runtime
