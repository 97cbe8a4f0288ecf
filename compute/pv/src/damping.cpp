// Eq. 7: D[I] = M (1 - sum_i L[i] sin(I pi / (d_i N))), returned as D/M.
#include <cmath>
#include <numbers>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {

std::vector<double> damping_profile(const PvParameters& pv, Phase phase) {
  const int n = pv.steps;
  std::vector<double> damping(static_cast<std::size_t>(n) + 1);
  for (int step = 0; step <= n; ++step) {
    // Exhalation replays the inhalation's control backwards (see pv.h).
    const int control_step = phase == Phase::inhale ? step : n - step;
    double relaxation = 0.0;
    for (std::size_t level = 0; level < pv.weights.size(); ++level) {
      relaxation +=
          pv.weights[level] * std::sin(control_step * std::numbers::pi / (pv.levels[level] * n));
    }
    damping[static_cast<std::size_t>(step)] = 1.0 - relaxation;
  }
  return damping;
}

}  // namespace lungstream::pv
