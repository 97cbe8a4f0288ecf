// The particle of seed section 4.1: a mass M pushed by a constant force through
// the damping of eq. 7. Its displacement per step is the volume increment.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

struct UnitResponse {
  std::vector<double> displacement, velocity, acceleration;
};

// The ratio per step of the relaxation with D = M and recoil k: the root of
// r^3 - r^2 + (3r - 1) k / 2 = 0 (see exhale_recoil_per_step), by Newton.
double relaxation_ratio(double k) {
  double r = 1.0 - 0.5 * k;
  for (int i = 0; i < 60; ++i)
    r -= (r * r * r - r * r + (3.0 * r - 1.0) * k / 2.0) / (3.0 * r * r - 2.0 * r + 1.5 * k);
  return r;
}

// Eqs. 2-4 with unit mass. With recoil 0 a unit force pushes the particle
// from rest at 0 (A = V = 0, section 4.1). With recoil k > 0 nothing pushes:
// the stiffness of eq. 1, K = k D, pulls the particle back from 1, so the
// damping that slows it also sets how fast it relaxes. It starts in the
// relaxation's own motion (an overdamped particle has no inertia to
// overcome), x[I] = r^I from the first step, so the flow does not spike.
UnitResponse respond(const std::vector<double>& damping, Integrator integrator, double recoil) {
  const std::size_t n = damping.size() - 1;
  UnitResponse r;
  r.displacement.assign(n + 1, 0.0);
  r.velocity.assign(n + 1, 0.0);
  r.acceleration.assign(n + 1, 0.0);
  if (recoil > 0.0) {
    const double ratio = relaxation_ratio(recoil);
    r.displacement[0] = 1.0;
    r.velocity[0] = -recoil / ratio;
    r.acceleration[0] = recoil * (1.0 - ratio) / (ratio * ratio);
  }
  for (std::size_t i = 1; i <= n; ++i) {
    const double x = r.displacement[i - 1], v = r.velocity[i - 1], a = r.acceleration[i - 1];
    r.displacement[i] = x + v + 0.5 * a;  // eq. 2: C[I]
    const double drive = recoil > 0.0 ? -recoil * damping[i] * x : 1.0;
    // Eqs. 3-4; the literal reading carries M A[I-1].
    const double inertia = integrator == Integrator::literal ? a : 0.0;
    r.acceleration[i] = drive + inertia - damping[i] * v;
    r.velocity[i] = v + r.acceleration[i];  // unit time step
  }
  return r;
}

Error not_scalable(const PvParameters& pv, const char* what, double value) {
  char message[200];
  std::snprintf(message, sizeof message,
                "the %s recurrence %s %g; it diverged and cannot be scaled to the tidal volume",
                pv.integrator == Integrator::literal ? "literal" : "damped", what, value);
  return invalid_argument(message);
}

// The response is linear in the drive, so one unit run and one scale move the
// phase by exactly `tidal_ml`. A driven phase scales its force; a passive
// exhalation relaxes from 1 towards 0 and stops at u_N when its N steps are
// over, so its path is shifted to end on FRC (its rest point lies just below).
Result<PhasePath> run_phase(const PvParameters& pv, Phase phase, double recoil) {
  PhasePath path;
  path.damping = damping_profile(pv, phase);
  const bool passive = phase == Phase::exhale && pv.exhalation == Exhalation::passive;
  const UnitResponse unit = respond(path.damping, pv.integrator, passive ? recoil : 0.0);
  const double end = unit.displacement.back();
  double scale = 0.0, origin = 0.0;  // volume = start + scale * (unit - origin)
  if (passive) {
    if (!std::isfinite(end) || end >= 1.0) return not_scalable(pv, "relaxes from 1 to", end);
    scale = pv.tidal_ml / (1.0 - end);
    origin = end;
  } else {
    if (!std::isfinite(end) || end <= 0.0) return not_scalable(pv, "ends at displacement", end);
    const double sign = phase == Phase::inhale ? 1.0 : -1.0;
    scale = sign * pv.tidal_ml / end;
    path.force_per_mass = scale;
  }
  const double start = phase == Phase::inhale || passive ? pv.frc_ml : pv.frc_ml + pv.tidal_ml;
  const std::size_t n = unit.displacement.size();
  path.volume_ml.resize(n);
  path.velocity_ml.resize(n);
  path.acceleration_ml.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    path.volume_ml[i] = start + scale * (unit.displacement[i] - origin);
    path.velocity_ml[i] = scale * unit.velocity[i];
    path.acceleration_ml[i] = scale * unit.acceleration[i];
  }
  // Land exactly: the scale is exact up to rounding, the contract says exact.
  path.volume_ml.front() = phase == Phase::inhale ? pv.frc_ml : pv.frc_ml + pv.tidal_ml;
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

Result<PvCurves> generate_curves(const PvParameters& pv, double exhale_recoil_per_step) {
  if (auto status = validate(pv); !status) return status.error();
  if (pv.exhalation == Exhalation::passive &&
      !(exhale_recoil_per_step > 0.0 && exhale_recoil_per_step <= 1.0))
    return invalid_argument("a passive exhalation needs a recoil per step in (0, 1], got " +
                            std::to_string(exhale_recoil_per_step));
  auto inhale = run_phase(pv, Phase::inhale, 0.0);
  if (!inhale) return inhale.error();
  auto exhale = run_phase(pv, Phase::exhale, exhale_recoil_per_step);
  if (!exhale) return exhale.error();
  return PvCurves{std::move(inhale).value(), std::move(exhale).value()};
}

double exhale_recoil_per_step(const Patient& patient) {
  const double tau_s = patient.mechanics.resistance_cmh2o_s_per_l *
                       patient.mechanics.compliance_ml_per_cmh2o / 1000.0;
  const double r =
      tau_s > 0.0 ? std::exp(-patient.pattern.expiratory_s() / patient.pv.steps / tau_s) : 0.0;
  // Steps much longer than tau (the formula passes 1 before r falls to 1/3):
  // the lung empties within about one step.
  if (r <= 1.0 / 3.0) return 1.0;
  // With D = M, eq. 2's half-acceleration term makes the relaxation's ratio per
  // step r solve r^3 - r^2 + (3r - 1) k / 2 = 0; this k makes r = exp(-step/tau).
  return std::min(1.0, r * r * (1.0 - r) / (1.5 * r - 0.5));
}

Result<PvCurves> generate_curves(const Patient& patient) {
  if (auto status = validate(patient); !status) return status.error();
  return generate_curves(patient.pv, exhale_recoil_per_step(patient));
}

}  // namespace lungstream::pv
