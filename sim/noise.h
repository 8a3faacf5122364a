// Noise hooks for robustness studies: what a receiver is *told* about a sender, never the
// ground truth. Pose noise is Gaussian on position and von Mises on heading (the paper's
// study: sigma = 0.4 m, 4 degrees); time noise shifts the reported sweep start.
#pragma once

#include "core/se2.h"
#include "core/sim_time.h"
#include "sim/random.h"

namespace v2v::sim {

struct PoseNoiseOptions {
  double position_sigma_m = 0.0;   // per axis
  double heading_sigma_deg = 0.0;  // von Mises with kappa = 1 / sigma^2
};

struct TimeNoiseOptions {
  double delay_s = 0.0;          // the sender's data is this much older than it claims
  double jitter_sigma_s = 0.0;   // Gaussian error on the reported timestamp
};

// Von Mises sample with mean `mu` and concentration `kappa` (Best & Fisher, 1979);
// kappa <= 0 means uniform on the circle.
double SampleVonMises(double mu, double kappa, Rng& rng);

// The pose a receiver is told, given the sender's true pose.
Se2 NoisyPose(const Se2& truth, const PoseNoiseOptions& options, Rng& rng);

// The sweep start a receiver is told, given the true one: truth + delay + jitter.
SimTime ReportedSweepStart(SimTime truth, const TimeNoiseOptions& options, Rng& rng);

}  // namespace v2v::sim
