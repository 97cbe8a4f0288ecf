// lungstream-pv fit: patient constants from a measured volume trace or PV samples.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "csv.h"
#include "lungstream/pv/patient_options.h"

namespace lungstream::pv::cli {
namespace {

struct FitOptions {
  PatientOptions initial;
  std::string csv;
  bool json = false;
};

std::vector<double> column(const Table& table, int index) {
  std::vector<double> values;
  values.reserve(table.rows.size());
  for (const auto& row : table.rows) values.push_back(row[static_cast<std::size_t>(index)]);
  return values;
}

nlohmann::json to_json(const FitResult& fit) {
  const PvParameters& pv = fit.patient.pv;
  nlohmann::json j{{"frc_ml", pv.frc_ml},
                   {"tidal_ml", pv.tidal_ml},
                   {"weights", pv.weights},
                   {"levels", pv.levels},
                   {"steps", pv.steps},
                   {"rms_ml", fit.rms_ml},
                   {"rms_percent_tv", fit.rms_percent_tv},
                   {"samples", fit.samples}};
  // I:E is reported as E over I (2 means 1:2); both are null for PV samples.
  j["breaths_per_min"] =
      fit.has_timing ? nlohmann::json(fit.patient.pattern.breaths_per_min) : nullptr;
  j["ie_ratio"] = fit.has_timing ? nlohmann::json(fit.patient.pattern.expiratory_ratio /
                                                  fit.patient.pattern.inspiratory_ratio)
                                 : nullptr;
  if (!fit.has_timing) j["compliance_ml_per_cmh2o"] = fit.patient.mechanics.compliance_ml_per_cmh2o;
  if (fit.has_timing) {
    j["fit"] = fit.mode == FitMode::periodic ? "periodic" : "per_breath";
    j["breaths"] = nlohmann::json::array();
    for (const BreathStatistics& b : fit.breaths)
      j["breaths"].push_back({{"start_s", b.start_s},
                              {"duration_s", b.duration_s},
                              {"inspiratory_s", b.inspiratory_s},
                              {"tidal_ml", b.tidal_ml},
                              {"rms_ml", b.rms_ml}});
  }
  return j;
}

void print_table(const FitResult& fit) {
  const PvParameters& pv = fit.patient.pv;
  std::string weights;
  for (double w : pv.weights) weights += (weights.empty() ? "" : ",") + fmt::format("{:.4g}", w);
  std::cout << fmt::format(
      "frc_ml          {:.1f}\ntidal_ml        {:.1f}\nweights         {}\n"
      "steps           {}\n",
      pv.frc_ml, pv.tidal_ml, weights, pv.steps);
  if (fit.has_timing)
    std::cout << fmt::format("breaths_per_min {:.2f}\nie_ratio        1:{:.2f}\n",
                             fit.patient.pattern.breaths_per_min,
                             fit.patient.pattern.expiratory_ratio);
  else
    std::cout << fmt::format("compliance      {:.1f} ml/cmH2O\n",
                             fit.patient.mechanics.compliance_ml_per_cmh2o);
  std::cout << fmt::format("rms_ml          {:.2f} ({:.2f}% of TV, {} samples)\n", fit.rms_ml,
                           fit.rms_percent_tv, fit.samples);
  if (!fit.has_timing) return;
  std::cout << fmt::format("fit             {}\n",
                           fit.mode == FitMode::periodic ? "periodic" : "per breath");
  std::cout << "breath  start_s  duration_s  inspiratory_s  tidal_ml  rms_ml\n";
  for (std::size_t k = 0; k < fit.breaths.size(); ++k) {
    const BreathStatistics& b = fit.breaths[k];
    std::cout << fmt::format("{:6}  {:7.2f}  {:10.2f}  {:13.2f}  {:8.1f}  {:6.2f}\n", k + 1,
                             b.start_s, b.duration_s, b.inspiratory_s, b.tidal_ml, b.rms_ml);
  }
}

int run_fit(const FitOptions& options) {
  auto initial = options.initial.build();
  if (!initial) return report(initial.error());
  auto table = read_csv(options.csv);
  if (!table) return report(table.error());
  const int volume = column_index(*table, "volume_ml");
  const int time = column_index(*table, "time_s");
  const int pressure = column_index(*table, "pressure_cmh2o");
  if (volume < 0 || (time < 0 && pressure < 0))
    return report(parse_error(options.csv + ": needs columns time_s,volume_ml (a trace) or "
                                            "pressure_cmh2o,volume_ml (PV samples)"));
  const bool trace = time >= 0;
  spdlog::info("fitting {} {} from {}", table->rows.size(), trace ? "trace samples" : "PV samples",
               options.csv);
  auto fit = trace ? fit_volume_trace(column(*table, time), column(*table, volume), initial->pv)
                   : fit_pv_samples(column(*table, pressure), column(*table, volume), initial->pv);
  if (!fit) return report(Error{fit.error().code, options.csv + ": " + fit.error().message});
  if (options.json)
    std::cout << to_json(*fit).dump(2) << '\n';
  else
    print_table(*fit);
  return kExitOk;
}

}  // namespace

Command add_fit_command(CLI::App& program) {
  auto options = std::make_shared<FitOptions>();
  CLI::App* app = program.add_subcommand(
      "fit", "Fit FRC, TV, weights, N (and rate, I:E for traces) to measured data");
  app->add_option("--csv", options->csv,
                  "Measured data: columns time_s,volume_ml or pressure_cmh2o,volume_ml")
      ->required();
  app->add_flag("--json", options->json, "Print one JSON object instead of a table");
  options->initial.add_to(*app, false);
  return {app, [options] { return run_fit(*options); }};
}

}  // namespace lungstream::pv::cli
