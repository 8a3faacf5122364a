// One vehicle process from its spec (node_spec.h): the experiment config, the scenario (for
// sensor sim), the sensor, the pipeline (or the synthetic processor) and the node, run until
// its sweeps end or it is stopped. `v2v node` is this call and a signal handler.
#pragma once

#include <functional>

#include "core/status.h"
#include "runtime/node/vehicle_node.h"
#include "vehicle/node_spec.h"

namespace v2v::vehicle {

// `on_node` sees the node just before it runs and nullptr once it returned (a signal handler
// calls VehicleNode::Stop on it). Errors: a bad spec, config, recording, weights or transport.
StatusOr<runtime::NodeSummary> RunVehicleNode(const NodeSpec& spec,
                                              const std::function<void(runtime::VehicleNode*)>& on_node = nullptr);

}  // namespace v2v::vehicle
