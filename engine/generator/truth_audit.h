#pragma once
// The truth audit: the generator's environmental and kinematic checks run on the recorded
// future of a sample, at the benchmark's step, on the track as the state estimate sees it
// (the same constant-velocity Kalman model, smoothed over the window), and with the same
// spline curvature as the candidates' check. A check that rejects what the driver really
// did is a wrong constraint, not a sampling gap.
#include "generator/candidates.h"

namespace prime {

// Not available (empty) where the target's future is not recorded at every step.
TruthAudit audit_truth(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings);

}  // namespace prime
