// lungstream-pv curve: one patient's inhalation and exhalation paths.
#include <spdlog/spdlog.h>

#include <memory>

#include "commands.h"
#include "curve_plots.h"
#include "lungstream/pv/patient_options.h"

namespace lungstream::pv::cli {
namespace {

struct CurveOptions {
  PatientOptions patient;
  std::string csv = "-", png, pv_png;
};

int run_curve(const CurveOptions& options) {
  auto patient = options.patient.build();
  if (!patient) return report(patient.error());
  auto timeline = BreathingTimeline::create(*patient);
  if (!timeline) return report(timeline.error());
  const PvCurves& curves = timeline->curves();
  const bool passive = patient->pv.exhalation == Exhalation::passive;
  spdlog::info(
      "N={} FRC={} ml TV={} ml: F/M inhale {:.4g} exhale {}, hysteresis area {:.0f} "
      "ml.steps, {} crossings, monotone {}",
      curves.steps(), patient->pv.frc_ml, patient->pv.tidal_ml, curves.inhale.force_per_mass,
      passive ? fmt::format("passive (recoil {:.4g} per step)", exhale_recoil_per_step(*patient))
              : fmt::format("{:.4g}", curves.exhale.force_per_mass),
      curves.hysteresis_area(), curves.crossings(),
      curves.monotone(Phase::inhale) && curves.monotone(Phase::exhale) ? "yes" : "no");
  if (auto status = write_csv(curve_table(curves), options.csv); !status)
    return report(status.error());
  if (options.csv != "-") spdlog::info("wrote {}", options.csv);
  if (!options.png.empty()) {
    Plot plot = volume_plot("PV relation (N = " + std::to_string(curves.steps()) + ")");
    add_curve_series(plot, curves, "", 1);
    if (auto status = render_png(plot, options.png); !status) return report(status.error());
    spdlog::info("wrote {}", options.png);
  }
  if (!options.pv_png.empty()) {
    if (auto status = render_png(pv_loop_plot(*timeline), options.pv_png); !status)
      return report(status.error());
    spdlog::info("wrote {}", options.pv_png);
  }
  return kExitOk;
}

}  // namespace

Command add_curve_command(CLI::App& program) {
  auto options = std::make_shared<CurveOptions>();
  CLI::App* app = program.add_subcommand(
      "curve", "Inhalation and exhalation volume over the steps of a breath (CSV, plots)");
  options->patient.add_to(*app);
  app->add_option("--csv", options->csv,
                  "CSV with step,inhale_ml,exhale_ml,inhale_damping,exhale_damping ('-' = stdout)")
      ->capture_default_str();
  app->add_option("--png", options->png, "Plot of both volume paths");
  app->add_option("--pv-png", options->pv_png, "Plot of the pressure-volume loop");
  return {app, [options] { return run_curve(*options); }};
}

}  // namespace lungstream::pv::cli
