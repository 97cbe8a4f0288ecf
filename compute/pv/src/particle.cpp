// The particle of seed section 4.1: a mass M pushed by a constant force through
// the damping of eq. 7. Its displacement per step is the volume increment.
#include <cmath>
#include <cstdio>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

struct UnitResponse {
  std::vector<double> displacement, velocity, acceleration;
};

// Eqs. 2-4 for F_ext/M = 1, starting at rest (A = V = 0, section 4.1).
UnitResponse respond_to_unit_force(const std::vector<double>& damping, Integrator integrator) {
  const std::size_t n = damping.size() - 1;
  UnitResponse r;
  r.displacement.assign(n + 1, 0.0);
  r.velocity.assign(n + 1, 0.0);
  r.acceleration.assign(n + 1, 0.0);
  for (std::size_t i = 1; i <= n; ++i) {
    const double v = r.velocity[i - 1], a = r.acceleration[i - 1];
    r.displacement[i] = r.displacement[i - 1] + v + 0.5 * a;  // eq. 2: C[I]
    // Eqs. 3-4 with unit mass and force; the literal reading carries M A[I-1].
    const double inertia = integrator == Integrator::literal ? a : 0.0;
    r.acceleration[i] = 1.0 + inertia - damping[i] * v;
    r.velocity[i] = v + r.acceleration[i];  // unit time step
  }
  return r;
}

// The response is linear in the force, so one unit run and one scale move the
// phase by exactly `tidal_ml` (sign -1 for exhalation, which starts at the top).
Result<PhasePath> run_phase(const PvParameters& pv, Phase phase) {
  PhasePath path;
  path.damping = damping_profile(pv, phase);
  const UnitResponse unit = respond_to_unit_force(path.damping, pv.integrator);
  const double gain = unit.displacement.back();
  if (!std::isfinite(gain) || gain <= 0.0) {
    char message[160];
    std::snprintf(message, sizeof message,
                  "the %s recurrence ends at displacement %g for a unit force; it diverged and "
                  "cannot be scaled to the tidal volume",
                  pv.integrator == Integrator::literal ? "literal" : "damped", gain);
    return invalid_argument(message);
  }
  const double sign = phase == Phase::inhale ? 1.0 : -1.0;
  const double start = phase == Phase::inhale ? pv.frc_ml : pv.frc_ml + pv.tidal_ml;
  const double scale = sign * pv.tidal_ml / gain;
  path.force_per_mass = scale;
  const std::size_t n = unit.displacement.size();
  path.volume_ml.resize(n);
  path.velocity_ml.resize(n);
  path.acceleration_ml.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    path.volume_ml[i] = start + scale * unit.displacement[i];
    path.velocity_ml[i] = scale * unit.velocity[i];
    path.acceleration_ml[i] = scale * unit.acceleration[i];
  }
  // Land exactly: the scale is exact up to rounding, the contract says exact.
  path.volume_ml.back() = phase == Phase::inhale ? pv.frc_ml + pv.tidal_ml : pv.frc_ml;
  return path;
}

}  // namespace

double PvCurves::exhale_plotted_ml(int step) const {
  return exhale.volume_ml[static_cast<std::size_t>(steps() - step)];
}

double PvCurves::hysteresis_area() const {
  double area = 0.0;  // trapezoids over unit steps
  for (int step = 0; step < steps(); ++step) {
    const double gap0 = exhale_plotted_ml(step) - inhale.volume_ml[static_cast<std::size_t>(step)];
    const double gap1 =
        exhale_plotted_ml(step + 1) - inhale.volume_ml[static_cast<std::size_t>(step + 1)];
    area += 0.5 * (gap0 + gap1);
  }
  return area;
}

int PvCurves::crossings() const {
  int count = 0;
  int side = 0;  // sign of the last gap that was clearly not zero
  for (int step = 1; step < steps(); ++step) {
    const double gap = exhale_plotted_ml(step) - inhale.volume_ml[static_cast<std::size_t>(step)];
    const int sign = gap > 1e-9 ? 1 : (gap < -1e-9 ? -1 : 0);
    if (sign != 0 && side != 0 && sign != side) ++count;
    if (sign != 0) side = sign;
  }
  return count;
}

bool PvCurves::monotone(Phase phase) const {
  const auto& v = phase == Phase::inhale ? inhale.volume_ml : exhale.volume_ml;
  const double direction = phase == Phase::inhale ? 1.0 : -1.0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (direction * (v[i] - v[i - 1]) < 0.0) return false;
  return true;
}

Result<PvCurves> generate_curves(const PvParameters& pv) {
  if (auto status = validate(pv); !status) return status.error();
  auto inhale = run_phase(pv, Phase::inhale);
  if (!inhale) return inhale.error();
  auto exhale = run_phase(pv, Phase::exhale);
  if (!exhale) return exhale.error();
  return PvCurves{std::move(inhale).value(), std::move(exhale).value()};
}

}  // namespace lungstream::pv
