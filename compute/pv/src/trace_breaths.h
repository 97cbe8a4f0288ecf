// The breaths of a measured volume trace, for the fit: where each inhalation
// rises through the middle of the volume range, and the whole breaths, each
// from its trough to the next one.
#pragma once

#include <cstddef>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::pv::detail {

struct TraceBreaths {
  // First sample above the upper threshold of each inhalation (two
  // thresholds, so noise near the middle is not a breath).
  std::vector<std::size_t> rises;
  // Whole breaths: breath k starts at its trough, sample starts[k], reaches
  // the end of inspiration at peaks[k] and ends where breath k + 1 starts, at
  // starts[k + 1]. A trace that begins or ends mid-breath leaves that part out.
  std::vector<std::size_t> starts, peaks;
  // The trace averaged over about 1/40 of a breath, where the levels of
  // troughs are read.
  std::vector<double> smooth;
  std::size_t whole() const { return peaks.size(); }
};

// `time_s` increasing, as long as `volume_ml`. Errors: a flat trace; fewer
// than two inhalations through the middle.
Result<TraceBreaths> find_breaths(const std::vector<double>& time_s,
                                  const std::vector<double>& volume_ml);

}  // namespace lungstream::pv::detail
