// Percentiles of a sample of durations (the client's latency report).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace lungstream::client {

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};

// Nearest-rank percentiles; all zero for an empty sample. Sorts `values`.
inline Percentiles percentiles(std::vector<double>& values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(k, 1, values.size()) - 1];
  };
  return {rank(0.50), rank(0.99), values.back()};
}

}  // namespace lungstream::client
