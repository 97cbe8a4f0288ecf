// Condition presets (the seed's future work). Each number and its source is
// listed in docs/pv-model.md, "Presets"; change both together.
#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

Patient normal_patient() { return Patient{}; }

// The seed's eq. 8 and figures: two levels, L = 1 and 0.1, divisors 1 and 2,
// N = 199, the exhalation driven by a constant force like the inhalation.
Patient paper_patient() {
  Patient p;
  p.pv.weights = {1.0, 0.1};
  p.pv.levels = {1.0, 2.0};
  p.pv.steps = 199;
  p.pv.exhalation = Exhalation::driven;
  return p;
}

Patient obstructive_patient() {
  Patient p;
  p.pv.frc_ml = 3500.0;  // air trapping: FRC raised to about 145% of normal
  p.pv.tidal_ml = 450.0;
  p.mechanics.compliance_ml_per_cmh2o = 150.0;  // elastic recoil lost: compliance raised
  p.mechanics.resistance_cmh2o_s_per_l = 8.0;   // airway resistance raised about 4x
  p.mechanics.peep_cmh2o = 0.0;
  p.pattern.breaths_per_min = 16.0;
  p.pattern.inspiratory_ratio = 1.0;
  p.pattern.expiratory_ratio = 3.0;  // slower, prolonged exhalation
  return p;
}

Patient restrictive_patient() {
  Patient p;
  p.pv.frc_ml = 1700.0;  // FRC and TLC lowered to about 70% of normal
  p.pv.tidal_ml = 350.0;
  p.mechanics.compliance_ml_per_cmh2o = 50.0;  // stiff lung: compliance about halved
  p.mechanics.resistance_cmh2o_s_per_l = 2.0;
  p.pattern.breaths_per_min = 24.0;  // rapid shallow breathing
  p.pattern.inspiratory_ratio = 1.0;
  p.pattern.expiratory_ratio = 1.5;
  return p;
}

}  // namespace

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all{
      {"normal",
       "healthy adult at rest: the seed's FRC and TV, a spread inhalation, passive exhalation",
       normal_patient()},
      {"obstructive", "emphysema: air trapping, high compliance and resistance, slow exhalation",
       obstructive_patient()},
      {"restrictive", "fibrosis: small stiff lung, rapid shallow breathing", restrictive_patient()},
      {"paper", "the seed paper's eq. 8 constants (its figures), driven exhalation",
       paper_patient()},
  };
  return all;
}

Result<Patient> find_preset(std::string_view name) {
  std::string known;
  for (const Preset& preset : presets()) {
    if (preset.name == name) return preset.patient;
    known += known.empty() ? "" : ", ";
    known += preset.name;
  }
  return invalid_argument("unknown preset '" + std::string(name) + "'; known presets: " + known);
}

}  // namespace lungstream::pv
