// A measured breathing trace: samples of flow and/or volume (and optionally
// airway pressure) at times on the sensor's clock, as a recording or a sensor
// gateway delivers them. BreathTracker (breath_tracker.h) follows them breath
// by breath.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::pv {

// One sample. At least one of volume and flow is present in a usable sample.
struct BreathSample {
  double time_s = 0.0;                   // on the sensor's (or recording's) clock, increasing
  std::optional<double> volume_ml;       // lung volume, absolute or relative to any baseline
  std::optional<double> flow_ml_s;       // airway flow, positive into the patient
  std::optional<double> pressure_cmh2o;  // airway pressure; carried along, not used to segment
};

// Bounds on what read_breath_trace_csv accepts; values outside are refused.
struct BreathTraceLimits {
  std::size_t max_rows = 86'400'000;    // 24 h at 1 kHz (56 bytes a row in memory)
  double min_interval_s = 0.0005;       // spacing below it is faster than 1 kHz plus jitter
  double max_abs_volume_ml = 20'000.0;  // beyond any human lung
  double max_abs_flow_ml_s = 20'000.0;  // 20 L/s, beyond a cough
  double max_abs_pressure_cmh2o = 200.0;
  double max_abs_time_s = 1e9;
};

// Reads a trace CSV: a header row, then one sample per row. Columns (any
// order): `time_s` and exactly one of `volume_ml`, `flow_ml_s`, `flow_l_min`
// (converted to ml/s on reading), optionally `pressure_cmh2o`. Any other column
// is refused, so a misspelt signal is never silently dropped. Blank lines and
// lines starting with '#' are skipped; CRLF line ends are accepted.
//
// Times must increase strictly, at most 1/min_interval_s apart; gaps of any
// length are allowed (the tracker treats a long one as a dropout).
//
// Returns the samples, or an Error whose one-line message names the file, the
// line number and the problem: a missing or unknown column, a cell that is not
// a finite number, a value out of range, a row with too few or too many cells,
// a time that goes backwards or repeats, more than max_rows rows, no samples.
// Nothing is allocated from what the file claims: rows are read one by one.
Result<std::vector<BreathSample>> read_breath_trace_csv(const std::filesystem::path& path,
                                                        const BreathTraceLimits& limits = {});

}  // namespace lungstream::pv
