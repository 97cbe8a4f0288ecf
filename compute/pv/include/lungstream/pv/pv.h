// The pressure-volume (PV) driver: the paper's Lagrangian particle whose
// displacement per step is the lung's volume increment (seed eqs. 1-8), the
// breathing timeline that samples it in real time, the single-compartment
// pressure, condition presets and fitting to measured data.
//
// Contract: functions that take user parameters validate them and return an
// Error with a one-line message naming the parameter; they never throw for bad
// input. Outputs are owned std::vectors; nothing is kept between calls.
// docs/pv-model.md maps every equation to the function that implements it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::pv {

// How eq. 4 is read. `damped` (default) is a damped particle, A = (F - D V)/M;
// `literal` adds M A[I-1] to the force as eq. 4 prints it, which makes the
// recurrence oscillate and diverge (docs/pv-model.md, "Two readings of eq. 4").
enum class Integrator { damped, literal };

// What moves the particle back down. `driven`: the constant external force of
// section 4.1, as for inhalation (the paper's figures). `passive`: no external
// force; the stiffness K of eq. 1 pulls it back to FRC against the damping, an
// exponential relaxation with tau = R C (docs/pv-model.md, "Passive exhalation").
enum class Exhalation { driven, passive };

// Parameters of the particle and its damping (seed sections 4.1 and 5). The
// defaults are the normal preset, a person at rest; the paper's eq. 8
// constants are the `paper` preset (docs/pv-model.md, "Presets").
struct PvParameters {
  double frc_ml = 2400.0;            // functional residual capacity, section 5
  double tidal_ml = 500.0;           // tidal volume, section 5
  int steps = 199;                   // N, steps per phase (eq. 8, Fig. 3a)
  std::vector<double> weights{0.7};  // L[i] of eq. 7 (eq. 8: 1 and 0.1)
  std::vector<double> levels{1.0};   // d_i of eq. 7, the level divisors (eq. 8: 1 and 2)
  Integrator integrator = Integrator::damped;
  Exhalation exhalation = Exhalation::passive;
};

// Single-compartment equation of motion, P = (V - FRC)/C + R dV/dt + PEEP.
struct MechanicsParameters {
  double compliance_ml_per_cmh2o = 100.0;  // respiratory system, spontaneous breathing
  double resistance_cmh2o_s_per_l = 2.0;   // airway resistance
  double peep_cmh2o = 0.0;                 // end-expiratory pressure; 0 when breathing unaided
};

// When breaths happen in real time.
struct BreathingPattern {
  double breaths_per_min = 15.0;
  double inspiratory_ratio = 1.0;  // I of I:E
  double expiratory_ratio = 2.0;   // E of I:E
  double inspiratory_s() const;
  double expiratory_s() const;
  double period_s() const;
};

// Everything that describes one patient's breathing.
struct Patient {
  PvParameters pv;
  MechanicsParameters mechanics;
  BreathingPattern pattern;
};

enum class Phase { inhale, exhale };
std::string_view phase_name(Phase phase);

// Each returns the first problem found, as a one-line message, or Ok.
Status validate(const PvParameters& pv);
Status validate(const MechanicsParameters& mechanics);
Status validate(const BreathingPattern& pattern);
Status validate(const Patient& patient);

// Damping D[I]/M for I = 0..N (eq. 7). Inhalation relaxes the control as eq. 7
// prints it; exhalation restores it, D_ex[I] = D_in[N - I], so the damping is
// continuous over a whole breath (Fig. 3b). Precondition: validate(pv) is Ok.
std::vector<double> damping_profile(const PvParameters& pv, Phase phase);

// One phase of the particle, in time order, I = 0..N, already normalised so that
// the phase moves exactly tidal_ml. Units: ml and steps.
struct PhasePath {
  std::vector<double> volume_ml;        // lung volume at step I
  std::vector<double> velocity_ml;      // V[I], volume per step
  std::vector<double> acceleration_ml;  // A[I], volume per step^2
  std::vector<double> damping;          // D[I]/M
  double force_per_mass = 0.0;          // F_ext/M that moves exactly tidal_ml; 0 when passive
};

struct PvCurves {
  PhasePath inhale;  // FRC -> FRC+TV
  PhasePath exhale;  // FRC+TV -> FRC, in time order
  int steps() const { return static_cast<int>(inhale.volume_ml.size()) - 1; }
  // The exhalation as the paper plots it: step j shows the volume the
  // exhalation passes N - j steps after it starts, so both paths run from FRC
  // at j = 0 to FRC+TV at j = N and hysteresis is the gap between them.
  double exhale_plotted_ml(int step) const;
  // Area between the plotted exhalation and the inhalation, in ml x steps.
  double hysteresis_area() const;
  // Times the plotted exhalation and the inhalation swap sides between steps 1
  // and N-1 (both meet at the ends by construction). 0 for a legitimate loop.
  int crossings() const;
  // Whether the phase's volume never steps backwards.
  bool monotone(Phase phase) const;
};

// Runs both phases (eqs. 2-4 with the damping of eq. 7). A passive exhalation
// needs its recoil K/M per step, in (0, 1]; a driven one ignores it. Errors:
// invalid parameters or recoil; a literal-mode run whose gain is not finite
// and positive.
Result<PvCurves> generate_curves(const PvParameters& pv, double exhale_recoil_per_step = 0.0);

// The recoil per step (the ratio K/D of eq. 1) that relaxes a passive
// exhalation with tau = R C when each of its N steps lasts Te/N.
// Precondition: validate(patient) is Ok.
double exhale_recoil_per_step(const Patient& patient);
// The curves of one patient: generate_curves with the patient's recoil.
Result<PvCurves> generate_curves(const Patient& patient);

// Pressure of the single-compartment model for a volume and flow (ml/s).
double pressure_cmh2o(const MechanicsParameters& mechanics, double frc_ml, double volume_ml,
                      double flow_ml_s);

struct BreathingSample {
  double time_s = 0.0;
  double volume_ml = 0.0;
  double flow_ml_s = 0.0;
  Phase phase = Phase::inhale;
  double phase_fraction = 0.0;  // 0 at the start of the phase, 1 at its end
  double pressure_cmh2o = 0.0;
};

// The lung in real time: the curves stretched over the inhalation and
// exhalation times of the pattern, repeated breath after breath. Within a step
// the volume follows eq. 2's Taylor form, so it is continuous everywhere,
// phase boundaries included. Cheap to sample: the server calls it every frame.
class BreathingTimeline {
 public:
  static Result<BreathingTimeline> create(const Patient& patient);
  BreathingSample sample(double time_s) const;
  const Patient& patient() const { return patient_; }
  const PvCurves& curves() const { return curves_; }

 private:
  BreathingTimeline(Patient patient, PvCurves curves);
  Patient patient_;
  PvCurves curves_;
};

// Named patients: normal, obstructive (emphysema), restrictive (fibrosis), and
// paper (the constants of the seed's eq. 8 and figures, driven exhalation).
// The numbers and their sources are in docs/pv-model.md, "Presets".
struct Preset {
  std::string_view name;
  std::string_view description;
  Patient patient;
};
const std::vector<Preset>& presets();
Result<Patient> find_preset(std::string_view name);

// Fitting patient constants to measurements (docs/pv-model.md, "Fitting").
// One whole breath of a volume trace, from its trough to the next one.
struct BreathStatistics {
  double start_s = 0.0, duration_s = 0.0, inspiratory_s = 0.0;
  double tidal_ml = 0.0;  // the fitted model's rise over this breath, scaled to it by least squares
  double rms_ml = 0.0;    // residual of the reported fit over this breath
};

// How a volume trace was fitted: one periodic breath for the whole trace, or
// each whole breath on its own measured timing, FRC and TV with one shared
// shape (weights, N); whichever leaves the smaller residual over the whole breaths.
enum class FitMode { periodic, per_breath };

struct FitResult {
  Patient patient;
  bool has_timing = false;  // breaths_per_min and I:E were fitted (volume traces only)
  double rms_ml = 0.0;      // residual of the fit, in ml
  double rms_percent_tv = 0.0;
  int samples = 0;  // samples the residual is over
  FitMode mode = FitMode::periodic;
  std::vector<BreathStatistics> breaths;  // volume traces: every whole breath, in order
};

// A volume trace: time_s strictly increasing, at least two breaths (two
// inhalations through the middle of the volume range). Per-breath fits report
// the median breath's FRC, TV, rate and I:E.
Result<FitResult> fit_volume_trace(const std::vector<double>& time_s,
                                   const std::vector<double>& volume_ml,
                                   const PvParameters& initial);
// PV samples in the order they were measured, around at least one loop.
Result<FitResult> fit_pv_samples(const std::vector<double>& pressure_cmh2o,
                                 const std::vector<double>& volume_ml, const PvParameters& initial);

}  // namespace lungstream::pv
