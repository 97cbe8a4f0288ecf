// lungstream-pv track: the breath tracker offline, one row per breath of a recording.
#include <spdlog/spdlog.h>

#include <memory>
#include <stdexcept>

#include "commands.h"
#include "csv.h"
#include "lungstream/pv/breath_trace.h"
#include "lungstream/pv/breath_tracker.h"

namespace lungstream::pv::cli {
namespace {

struct TrackOptions {
  std::string csv, out = "-";
  BreathTrackerOptions tracker;
};

constexpr const char* kTrackHelp =
    "Input CSV: a header row, then one sample per row. Columns, in any order: time_s (seconds,\n"
    "strictly increasing, at most 1000 Hz; irregular spacing and gaps allowed) and exactly one\n"
    "of volume_ml, flow_ml_s, flow_l_min (flow positive into the patient; L/min is converted to\n"
    "ml/s), optionally pressure_cmh2o (read, not used). Any other column is refused. Blank\n"
    "lines and lines starting with '#' are skipped. A bad row is one error naming its line.\n"
    "\n"
    "Output CSV, one row per whole breath (from one start of inhalation to the next):\n"
    "  breath     1 for the first whole breath\n"
    "  start_s    start of inhalation, on the input's clock\n"
    "  inhale_s   start of inhalation to start of exhalation (end-inspiratory pause included)\n"
    "  exhale_s   start of exhalation to the next inhalation (end-expiratory pause included)\n"
    "  tidal_ml   inspired volume, leak removed\n"
    "  rate_bpm   60 / (inhale_s + exhale_s)\n"
    "A gap longer than --max-gap-s drops the breath it cuts. The method is in docs/pv-model.md,\n"
    "\"Following a measured breathing signal\".";

Table breath_table(const std::vector<Breath>& breaths) {
  Table table;
  table.columns = {"breath", "start_s", "inhale_s", "exhale_s", "tidal_ml", "rate_bpm"};
  for (const Breath& b : breaths)
    table.rows.push_back({static_cast<double>(b.index + 1), b.start_s, b.inhale_s, b.exhale_s,
                          b.tidal_ml, b.rate_bpm()});
  return table;
}

int run_track(const TrackOptions& options) {
  if (auto valid = BreathTracker::validate(options.tracker); !valid)
    return report(invalid_argument("--max-gap-s: " + valid.error().message));
  auto samples = read_breath_trace_csv(options.csv);
  if (!samples) return report(samples.error());
  BreathTracker tracker(options.tracker);
  std::vector<Breath> breaths;
  for (const BreathSample& sample : *samples) {
    // The reader already refused what the tracker would; a refusal here is a bug.
    if (tracker.add(sample) != SampleVerdict::accepted)
      throw std::logic_error("a sample the reader accepted was refused by the tracker");
    if (tracker.counters().breaths > breaths.size()) breaths.push_back(*tracker.last_breath());
  }
  const auto& counters = tracker.counters();
  const BreathEstimates last = tracker.estimates();
  if (breaths.empty())
    spdlog::warn("{}: {} samples, no whole breath found", options.csv, samples->size());
  else
    spdlog::info(
        "{}: {} samples, {} breaths, {} dropouts; last {}: TV {:.0f} ml, {:.1f} breaths/min, "
        "I:E 1:{:.2f}, leak {:.1f} ml/s",
        options.csv, samples->size(), breaths.size(), counters.dropouts, last.breaths,
        last.tidal_ml, last.breaths_per_min, last.ie_ratio, last.leak_ml_s);
  if (auto status = write_csv(breath_table(breaths), options.out); !status)
    return report(status.error());
  if (options.out != "-") spdlog::info("wrote {}", options.out);
  return kExitOk;
}

}  // namespace

Command add_track_command(CLI::App& program) {
  auto options = std::make_shared<TrackOptions>();
  CLI::App* app = program.add_subcommand(
      "track", "Follow a recorded breathing trace breath by breath (the live tracker, offline)");
  app->add_option("--csv", options->csv, "Trace: time_s and volume_ml, flow_ml_s or flow_l_min")
      ->required();
  app->add_option("--out", options->out,
                  "Breaths CSV: breath,start_s,inhale_s,exhale_s,tidal_ml,rate_bpm ('-' = stdout)")
      ->capture_default_str();
  app->add_option("--max-gap-s", options->tracker.max_gap_s,
                  "A longer gap between samples is a dropout")
      ->capture_default_str();
  app->footer(kTrackHelp);
  return {app, [options] { return run_track(*options); }};
}

}  // namespace lungstream::pv::cli
