// Parameter checks: every user-facing number is refused here, with the reason,
// before any simulation runs.
#include <cmath>
#include <cstdio>
#include <string>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

constexpr int kMaxSteps = 100000;
constexpr std::size_t kMaxLevels = 16;
constexpr double kMaxLungVolumeMl = 10000.0;  // far above any adult total lung capacity

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

double BreathingPattern::inspiratory_s() const {
  return period_s() * inspiratory_ratio / (inspiratory_ratio + expiratory_ratio);
}
double BreathingPattern::expiratory_s() const { return period_s() - inspiratory_s(); }
double BreathingPattern::period_s() const { return 60.0 / breaths_per_min; }

std::string_view phase_name(Phase phase) { return phase == Phase::inhale ? "inhale" : "exhale"; }

Status validate(const PvParameters& pv) {
  if (!std::isfinite(pv.frc_ml) || pv.frc_ml <= 0.0 || pv.frc_ml > kMaxLungVolumeMl)
    return invalid_argument("FRC must be between 0 and 10000 ml, got " + number(pv.frc_ml));
  if (!std::isfinite(pv.tidal_ml) || pv.tidal_ml <= 0.0 || pv.tidal_ml > kMaxLungVolumeMl)
    return invalid_argument("tidal volume must be between 0 and 10000 ml, got " +
                            number(pv.tidal_ml));
  if (pv.frc_ml + pv.tidal_ml > kMaxLungVolumeMl)
    return invalid_argument("FRC + tidal volume exceeds 10000 ml");
  if (pv.steps < 2 || pv.steps > kMaxSteps)
    return invalid_argument("steps N must be between 2 and 100000, got " +
                            std::to_string(pv.steps));
  if (pv.weights.empty() || pv.weights.size() > kMaxLevels)
    return invalid_argument("between 1 and 16 damping weights are needed, got " +
                            std::to_string(pv.weights.size()));
  if (pv.weights.size() != pv.levels.size())
    return invalid_argument("got " + std::to_string(pv.weights.size()) + " weights but " +
                            std::to_string(pv.levels.size()) +
                            " level divisors; give one per level");
  for (std::size_t i = 0; i < pv.weights.size(); ++i) {
    const std::string which = "level " + std::to_string(i + 1);
    // Negative weights would lift D above M, the maximum of eq. 7.
    if (!std::isfinite(pv.weights[i]) || pv.weights[i] < 0.0)
      return invalid_argument("weight of " + which + " must be finite and >= 0, got " +
                              number(pv.weights[i]));
    // Divisors below 1 take the sine past pi, where it turns negative.
    if (!std::isfinite(pv.levels[i]) || pv.levels[i] < 1.0 || pv.levels[i] > 1000.0)
      return invalid_argument("divisor of " + which + " must be between 1 and 1000, got " +
                              number(pv.levels[i]));
  }
  // D <= -M would more than double the particle's velocity every step: the
  // "damping" would be a motor, and the curve meaningless.
  const std::vector<double> damping = damping_profile(pv, Phase::inhale);
  for (std::size_t step = 0; step < damping.size(); ++step) {
    if (damping[step] <= -1.0)
      return invalid_argument("weights make the damping D/M reach " + number(damping[step]) +
                              " at step " + std::to_string(step) +
                              "; it must stay above -1 (lower the weights)");
  }
  return Ok{};
}

Status validate(const MechanicsParameters& mechanics) {
  if (!std::isfinite(mechanics.compliance_ml_per_cmh2o) ||
      mechanics.compliance_ml_per_cmh2o <= 0.0 || mechanics.compliance_ml_per_cmh2o > 10000.0)
    return invalid_argument("compliance must be between 0 and 10000 ml/cmH2O, got " +
                            number(mechanics.compliance_ml_per_cmh2o));
  if (!std::isfinite(mechanics.resistance_cmh2o_s_per_l) ||
      mechanics.resistance_cmh2o_s_per_l < 0.0 || mechanics.resistance_cmh2o_s_per_l > 1000.0)
    return invalid_argument("resistance must be between 0 and 1000 cmH2O.s/L, got " +
                            number(mechanics.resistance_cmh2o_s_per_l));
  if (!std::isfinite(mechanics.peep_cmh2o) || std::abs(mechanics.peep_cmh2o) > 100.0)
    return invalid_argument("PEEP must be between -100 and 100 cmH2O, got " +
                            number(mechanics.peep_cmh2o));
  return Ok{};
}

Status validate(const BreathingPattern& pattern) {
  if (!std::isfinite(pattern.breaths_per_min) || pattern.breaths_per_min <= 0.0 ||
      pattern.breaths_per_min > 200.0)
    return invalid_argument("breaths per minute must be between 0 and 200, got " +
                            number(pattern.breaths_per_min));
  if (!std::isfinite(pattern.inspiratory_ratio) || !std::isfinite(pattern.expiratory_ratio) ||
      pattern.inspiratory_ratio <= 0.0 || pattern.expiratory_ratio <= 0.0)
    return invalid_argument("I:E ratio needs two positive numbers, got " +
                            number(pattern.inspiratory_ratio) + ":" +
                            number(pattern.expiratory_ratio));
  const double ratio = pattern.expiratory_ratio / pattern.inspiratory_ratio;
  if (ratio < 0.05 || ratio > 20.0)
    return invalid_argument("I:E ratio must lie between 20:1 and 1:20, got " +
                            number(pattern.inspiratory_ratio) + ":" +
                            number(pattern.expiratory_ratio));
  return Ok{};
}

Status validate(const Patient& patient) {
  if (auto status = validate(patient.pv); !status) return status;
  if (auto status = validate(patient.mechanics); !status) return status;
  return validate(patient.pattern);
}

}  // namespace lungstream::pv
