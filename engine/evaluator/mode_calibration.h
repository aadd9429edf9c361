#pragma once
// The probability of each of the K modes, from two things known of every pick of the mass
// cover: its covered mass m (the model's chance that the truth ends within
// predict.nms_threshold_m of it, counted once over the K) and its spread s, the expected
// endpoint distance from the pick to the model's candidate distribution (small for a
// central pick, large for an outlying branch).
//
//   p_k  proportional to  m_k^a * s_k^-b
//
// a conditional logit in (log m, log s) over the K. (a, b) = (1, 0) is the cover's own
// renormalised mass. Fitted by maximum likelihood of "pick k is the one nearest the truth"
// (the mode that minFDE6 and Brier-minFDE score) on training samples, p_k estimates that
// event. The mass alone overrates a tight cluster on one branch: with b > 0 the most
// probable mode leans to the central pick, the single guess that minimises the expected
// endpoint error (minFDE1) under the model. Scale-free: multiplying every spread by one
// factor (another speed, another horizon) leaves the probabilities as they are.
// Plain values, no torch.
#include "geometry/polyline.h"

#include <cstddef>
#include <vector>

namespace prime {

// Floors under which a mass or spread counts as that floor: a filler pick of mass 0 keeps
// a vanishing probability (1e-6 of the largest mass's, to the power a) rather than log(0),
// and the spread of a pick on a single certain candidate stays finite.
constexpr double kModeMassFloor = 1e-6;  // relative to the sample's largest mass
constexpr double kModeSpreadFloorM = 1e-3;

// p over the K (same order as the inputs), summing to 1; uniform when every mass is 0 and
// every spread equal. Throws
// std::invalid_argument when the lists differ in length.
std::vector<double> mode_probabilities(const std::vector<double>& mass, const std::vector<double>& spread,
                                       double mass_power, double spread_power);

// s for a pick at endpoint `pick`: sum_n scores[n] |endpoints[n] - pick| (scores summing to 1).
double mode_spread(const std::vector<Vec2>& endpoints, const std::vector<double>& scores, const Vec2& pick);

// One training sample for the fit: its K picks' masses and spreads, and which pick ended
// nearest the truth.
struct ModeCase {
  std::vector<double> mass, spread;
  std::size_t nearest = 0;
};

// Mean negative log-likelihood of the cases' nearest picks under (a, b).
double mode_log_loss(const std::vector<ModeCase>& cases, double mass_power, double spread_power);

struct ModeCalibration {
  double mass_power = 1.0, spread_power = 0.0;
  double loss_before = 0.0, loss_after = 0.0;  // mode_log_loss at the start and at the fit
  std::size_t cases = 0, iterations = 0;
  bool converged = false;  // the gradient's norm fell below 1e-9 per case
};

// Maximum likelihood (a, b) by Newton's method with a halving line search (the loss is
// convex), from (start_mass_power, start_spread_power). Cases with fewer than two picks
// carry no information and are left out. Throws std::invalid_argument for no usable case
// or a nearest index outside its picks.
ModeCalibration fit_mode_calibration(const std::vector<ModeCase>& cases, double start_mass_power = 1.0,
                                     double start_spread_power = 0.0);

}  // namespace prime
