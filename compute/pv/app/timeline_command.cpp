// lungstream-pv timeline: the lung at real times, as the server samples it.
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>

#include "commands.h"
#include "csv.h"
#include "lungstream/pv/patient_options.h"
#include "plot.h"

namespace lungstream::pv::cli {
namespace {

struct TimelineOptions {
  PatientOptions patient;
  double hz = 60.0, seconds = 12.0;
  std::string csv = "-", png;
};

int run_timeline(const TimelineOptions& options) {
  if (!std::isfinite(options.hz) || options.hz <= 0.0 || options.hz > 100000.0)
    return report(invalid_argument("--hz must be between 0 and 100000"));
  if (!std::isfinite(options.seconds) || options.seconds <= 0.0 ||
      options.seconds * options.hz > 50'000'000.0)
    return report(invalid_argument("--seconds must be positive and give at most 50 million rows"));
  auto patient = options.patient.build();
  if (!patient) return report(patient.error());
  auto timeline = BreathingTimeline::create(*patient);
  if (!timeline) return report(timeline.error());

  Table table;
  table.columns = {"time_s", "volume_ml", "flow_ml_s", "phase", "phase_fraction", "pressure_cmh2o"};
  Series volume{"Volume (ml)", {}, {}, "lines lc 1"};
  const auto rows = static_cast<long>(std::floor(options.seconds * options.hz + 1e-9)) + 1;
  for (long k = 0; k < rows; ++k) {
    const BreathingSample s = timeline->sample(double(k) / options.hz);
    // phase is 0 for inhalation and 1 for exhalation, so the CSV stays numeric.
    table.rows.push_back({s.time_s, s.volume_ml, s.flow_ml_s, s.phase == Phase::inhale ? 0.0 : 1.0,
                          s.phase_fraction, s.pressure_cmh2o});
    volume.x.push_back(s.time_s);
    volume.y.push_back(s.volume_ml);
  }
  spdlog::info("{} samples at {} Hz: {} breaths/min, I:E {}:{}, period {:.3f} s", rows, options.hz,
               patient->pattern.breaths_per_min, patient->pattern.inspiratory_ratio,
               patient->pattern.expiratory_ratio, patient->pattern.period_s());
  if (auto status = write_csv(table, options.csv); !status) return report(status.error());
  if (options.csv != "-") spdlog::info("wrote {}", options.csv);
  if (!options.png.empty()) {
    Plot plot{"Breathing timeline", "Time (s)", "Volume (ml)", {std::move(volume)}};
    if (auto status = render_png(plot, options.png); !status) return report(status.error());
    spdlog::info("wrote {}", options.png);
  }
  return kExitOk;
}

}  // namespace

Command add_timeline_command(CLI::App& program) {
  auto options = std::make_shared<TimelineOptions>();
  CLI::App* app =
      program.add_subcommand("timeline", "Volume, flow, phase and pressure sampled at real times");
  options->patient.add_to(*app);
  app->add_option("--hz", options->hz, "Samples per second")->capture_default_str();
  app->add_option("--seconds", options->seconds, "Duration")->capture_default_str();
  app->add_option("--csv", options->csv,
                  "CSV with time_s,volume_ml,flow_ml_s,phase,phase_fraction,pressure_cmh2o "
                  "(phase: 0 inhale, 1 exhale; '-' = stdout)")
      ->capture_default_str();
  app->add_option("--png", options->png, "Plot of volume against time");
  return {app, [options] { return run_timeline(*options); }};
}

}  // namespace lungstream::pv::cli
