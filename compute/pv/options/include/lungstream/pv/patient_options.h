// The patient flags every lungstream-pv command shares: --preset first, then
// any explicit flag overrides the preset's value.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "lungstream/pv/pv.h"

namespace lungstream::pv::cli {

class PatientOptions {
 public:
  // `preset` is what --preset defaults to.
  explicit PatientOptions(std::string preset = "normal") : preset_(std::move(preset)) {}
  // Registers the flags on `command`. `with_timing` adds --breaths-per-min and --ie.
  void add_to(CLI::App& command, bool with_timing = true);
  // The preset with the overrides applied, validated.
  Result<Patient> build() const;

 private:
  std::string preset_;
  std::string integrator_ = "damped";
  double frc_ = 0, tidal_ = 0, compliance_ = 0, resistance_ = 0, peep_ = 0, rate_ = 0;
  int steps_ = 0;
  std::vector<double> weights_, levels_;
  std::string ie_;
  CLI::Option *frc_opt_ = nullptr, *tidal_opt_ = nullptr, *steps_opt_ = nullptr,
              *weights_opt_ = nullptr, *levels_opt_ = nullptr, *compliance_opt_ = nullptr,
              *resistance_opt_ = nullptr, *peep_opt_ = nullptr, *rate_opt_ = nullptr,
              *ie_opt_ = nullptr;
};

// "1:2" -> {1, 2}.
Result<std::pair<double, double>> parse_ie_ratio(const std::string& text);

}  // namespace lungstream::pv::cli
