#include "lungstream/pv/patient_options.h"

#include <cerrno>
#include <cstdlib>

namespace lungstream::pv::cli {

void PatientOptions::add_to(CLI::App& command, bool with_timing) {
  std::string names;
  for (const Preset& p : presets()) names += (names.empty() ? "" : ", ") + std::string(p.name);
  command.add_option("--preset", preset_, "Condition preset (" + names + ")")
      ->capture_default_str();
  frc_opt_ = command.add_option("--frc", frc_, "Functional residual capacity, ml (preset value; normal 2400)");
  tidal_opt_ = command.add_option("--tidal", tidal_, "Tidal volume, ml (preset value; normal 500)");
  steps_opt_ = command.add_option("--steps", steps_, "Steps N per phase (preset value; normal 199)");
  weights_opt_ =
      command.add_option("--weights", weights_, "Damping weights L1,L2,... (preset value; normal 0.7)")
          ->delimiter(',');
  levels_opt_ = command.add_option("--levels", levels_, "Level divisors d1,d2,... (preset value; normal 1)")
                    ->delimiter(',');
  command.add_option("--integrator", integrator_, "Reading of eq. 4: damped or literal")
      ->check(CLI::IsMember({"damped", "literal"}))
      ->capture_default_str();
  compliance_opt_ =
      command.add_option("--compliance", compliance_, "Compliance, ml/cmH2O (preset value; normal 100)");
  resistance_opt_ =
      command.add_option("--resistance", resistance_, "Airway resistance, cmH2O.s/L (preset value; normal 2)");
  peep_opt_ = command.add_option("--peep", peep_, "End-expiratory pressure, cmH2O (preset value; normal 0)");
  if (with_timing) {
    rate_opt_ = command.add_option("--breaths-per-min", rate_, "Breathing rate (preset value; normal 15)");
    ie_opt_ = command.add_option("--ie", ie_, "Inspiration:expiration ratio (preset value; normal 1:2)");
  }
}

Result<Patient> PatientOptions::build() const {
  auto preset = find_preset(preset_);
  if (!preset) return preset.error();
  Patient patient = *preset;
  auto given = [](const CLI::Option* option) { return option != nullptr && option->count() > 0; };
  if (given(frc_opt_)) patient.pv.frc_ml = frc_;
  if (given(tidal_opt_)) patient.pv.tidal_ml = tidal_;
  if (given(steps_opt_)) patient.pv.steps = steps_;
  if (given(weights_opt_)) patient.pv.weights = weights_;
  if (given(levels_opt_)) patient.pv.levels = levels_;
  // One weight and no divisors: the divisors are the level numbers, as in eq. 7.
  if (given(weights_opt_) && !given(levels_opt_) && weights_.size() != patient.pv.levels.size()) {
    patient.pv.levels.clear();
    for (std::size_t i = 0; i < weights_.size(); ++i) patient.pv.levels.push_back(double(i + 1));
  }
  patient.pv.integrator = integrator_ == "literal" ? Integrator::literal : Integrator::damped;
  if (given(compliance_opt_)) patient.mechanics.compliance_ml_per_cmh2o = compliance_;
  if (given(resistance_opt_)) patient.mechanics.resistance_cmh2o_s_per_l = resistance_;
  if (given(peep_opt_)) patient.mechanics.peep_cmh2o = peep_;
  if (given(rate_opt_)) patient.pattern.breaths_per_min = rate_;
  if (given(ie_opt_)) {
    auto ratio = parse_ie_ratio(ie_);
    if (!ratio) return ratio.error();
    patient.pattern.inspiratory_ratio = ratio->first;
    patient.pattern.expiratory_ratio = ratio->second;
  }
  if (auto status = validate(patient); !status) return status.error();
  return patient;
}

Result<std::pair<double, double>> parse_ie_ratio(const std::string& text) {
  const auto colon = text.find(':');
  auto bad = [&] {
    return invalid_argument("--ie wants two numbers like 1:2, got '" + text + "'");
  };
  if (colon == std::string::npos) return bad();
  const std::string left = text.substr(0, colon), right = text.substr(colon + 1);
  char* end = nullptr;
  errno = 0;
  const double inspiration = std::strtod(left.c_str(), &end);
  if (left.empty() || *end != '\0' || errno) return bad();
  const double expiration = std::strtod(right.c_str(), &end);
  if (right.empty() || *end != '\0' || errno) return bad();
  return std::pair{inspiration, expiration};
}

}  // namespace lungstream::pv::cli
