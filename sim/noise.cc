#include "sim/noise.h"

#include <cmath>

#include "core/angle.h"

namespace v2v::sim {

double SampleVonMises(double mu, double kappa, Rng& rng) {
  if (kappa <= 1e-9) return WrapAngle(mu + rng.Uniform(-kPi, kPi));
  const double tau = 1.0 + std::sqrt(1.0 + 4.0 * kappa * kappa);
  const double rho = (tau - std::sqrt(2.0 * tau)) / (2.0 * kappa);
  const double r = (1.0 + rho * rho) / (2.0 * rho);
  while (true) {
    const double u1 = rng.Uniform(), u2 = rng.Uniform(), u3 = rng.Uniform();
    const double z = std::cos(kPi * u1);
    const double f = (1.0 + r * z) / (r + z);
    const double c = kappa * (r - f);
    if (c * (2.0 - c) - u2 > 0.0 || std::log(c / u2) + 1.0 - c >= 0.0) {
      const double theta = (u3 > 0.5 ? 1.0 : -1.0) * std::acos(std::clamp(f, -1.0, 1.0));
      return WrapAngle(mu + theta);
    }
  }
}

Se2 NoisyPose(const Se2& truth, const PoseNoiseOptions& o, Rng& rng) {
  const double sigma = DegToRad(o.heading_sigma_deg);
  const double heading = sigma > 0 ? SampleVonMises(truth.heading(), 1.0 / (sigma * sigma), rng) : truth.heading();
  return Se2(truth.x() + rng.Normal(0.0, o.position_sigma_m), truth.y() + rng.Normal(0.0, o.position_sigma_m), heading);
}

SimTime ReportedSweepStart(SimTime truth, const TimeNoiseOptions& o, Rng& rng) {
  const double jitter = o.jitter_sigma_s > 0 ? rng.Normal(0.0, o.jitter_sigma_s) : 0.0;
  return truth + SimDuration::Seconds(o.delay_s + jitter);
}

}  // namespace v2v::sim
