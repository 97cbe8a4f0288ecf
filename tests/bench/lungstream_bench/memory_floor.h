// The host's memory-bandwidth floor, measured in the benchmark's own run so a
// time is always read as a ratio to it.
#pragma once

#include <cstddef>
#include <vector>

namespace lungstream::bench {

// One operation's cost: elapsed time, and the process's CPU time (all
// threads), which other programs on a loaded machine inflate far less.
struct Cost {
  double wall_ms = 0.0;
  double cpu_ms = 0.0;
};

// The medians of a few timed memcpy calls of `bytes` (each reads and writes
// them once), the first left out as the warm-up.
Cost memcpy_floor(std::size_t bytes);

// The process's CPU time so far, all threads, in milliseconds.
double process_cpu_ms();

double median(std::vector<double> values);

}  // namespace lungstream::bench
