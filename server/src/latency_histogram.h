// Durations summarized for the stats file and the metrics: exact count, mean
// and max, and percentiles from log-spaced buckets (2% wide, 1 us to 1000 s),
// so memory stays fixed however long the server runs. A percentile is the
// geometric middle of its bucket: within 1% of a true sample value.
#pragma once

#include <array>
#include <cstdint>

namespace lungstream::server {

class LatencyHistogram {
 public:
  // Adds one duration in milliseconds (negative counts as 0; NaN is ignored).
  void add(double ms);

  std::uint64_t count() const { return count_; }
  double sum() const { return sum_; }
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  double max() const { return max_; }
  // The q-quantile (0 < q <= 1) in ms; 0 when empty.
  double percentile(double q) const;

 private:
  static constexpr double kMinMs = 1e-3;
  static constexpr double kGrowth = 1.02;
  static constexpr std::size_t kBuckets = 1400;  // 1e-3 * 1.02^1400 > 1e6 ms
  static std::size_t bucket_of(double ms);

  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
};

}  // namespace lungstream::server
