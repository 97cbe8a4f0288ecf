// A recorded-style trace, as a ventilator or a patient simulator exports one:
// flow in L/min at an irregular ~50 Hz printed to four significant digits,
// airway pressure alongside, a comment header; with a sigh and a pause.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "breath_synthetic_trace.h"

namespace lungstream::pv::testing {

inline SyntheticTrace recorded_style_trace(unsigned seed) {
  auto breaths = irregular_breaths(26, seed);
  breaths[9].tidal_ml = 1200.0;  // a sigh
  breaths[9].inhale_s = 2.2;
  breaths[15].end_expiratory_pause_s = 2.0;
  TraceOptions options;
  options.rate_hz = 50.0;
  options.spacing_jitter = 0.2;
  options.flow_noise_ml_s = 10.0;
  options.leak_ml_s = 20.0;
  options.seed = seed;
  return make_trace(breaths, options);
}

// Writes a flow trace as the device would, with a pressure from the
// single-compartment equation (PEEP 5, C 50 ml/cmH2O, R 10 cmH2O s/L).
inline void write_recorded_csv(const std::filesystem::path& path, const SyntheticTrace& trace) {
  std::ofstream out(path);
  out << "# exported by a patient simulator, 50 Hz\n"
      << "time_s,flow_l_min,pressure_cmh2o\n";
  double volume_ml = 0.0;
  double previous_s = trace.samples.front().time_s, previous_flow = 0.0;
  char row[96];
  for (const auto& sample : trace.samples) {
    const double flow = *sample.flow_ml_s;
    volume_ml += 0.5 * (flow + previous_flow) * (sample.time_s - previous_s);
    previous_s = sample.time_s;
    previous_flow = flow;
    const double pressure = 5.0 + volume_ml / 50.0 + 10.0 * flow / 1000.0;
    std::snprintf(row, sizeof row, "%.3f,%.4g,%.3g\n", sample.time_s, flow * 60.0 / 1000.0,
                  pressure);
    out << row;
  }
}

}  // namespace lungstream::pv::testing
