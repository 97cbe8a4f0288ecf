// The breathing timeline: the two phase paths stretched over real time.
#include <algorithm>
#include <cmath>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {

BreathingTimeline::BreathingTimeline(Patient patient, PvCurves curves)
    : patient_(std::move(patient)), curves_(std::move(curves)) {}

Result<BreathingTimeline> BreathingTimeline::create(const Patient& patient) {
  if (auto status = validate(patient); !status) return status.error();
  auto curves = generate_curves(patient);
  if (!curves) return curves.error();
  return BreathingTimeline(patient, std::move(curves).value());
}

BreathingSample BreathingTimeline::sample(double time_s) const {
  const BreathingPattern& pattern = patient_.pattern;
  const double period = pattern.period_s();
  const double inspiration = pattern.inspiratory_s();
  double in_cycle = std::fmod(time_s, period);
  if (in_cycle < 0.0) in_cycle += period;

  BreathingSample out;
  out.time_s = time_s;
  out.phase = in_cycle < inspiration ? Phase::inhale : Phase::exhale;
  const double phase_duration = out.phase == Phase::inhale ? inspiration : pattern.expiratory_s();
  const double phase_time = out.phase == Phase::inhale ? in_cycle : in_cycle - inspiration;
  out.phase_fraction = std::clamp(phase_time / phase_duration, 0.0, 1.0);

  const PhasePath& path = out.phase == Phase::inhale ? curves_.inhale : curves_.exhale;
  const int n = curves_.steps();
  const double position = out.phase_fraction * n;
  const int step = std::min(static_cast<int>(position), n - 1);
  const double tau = position - step;
  const auto i = static_cast<std::size_t>(step);
  // Eq. 2 inside the step: x(tau) = x + V tau + A tau^2 / 2, exact at tau = 1.
  const double velocity = path.velocity_ml[i], acceleration = path.acceleration_ml[i];
  out.volume_ml = path.volume_ml[i] + velocity * tau + 0.5 * acceleration * tau * tau;
  const double step_s = phase_duration / n;
  out.flow_ml_s = (velocity + acceleration * tau) / step_s;
  out.pressure_cmh2o =
      pressure_cmh2o(patient_.mechanics, patient_.pv.frc_ml, out.volume_ml, out.flow_ml_s);
  return out;
}

}  // namespace lungstream::pv
