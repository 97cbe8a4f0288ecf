#include "latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace lungstream::server {

std::size_t LatencyHistogram::bucket_of(double ms) {
  // Bucket 0 holds everything below kMinMs (zero included).
  if (!(ms >= kMinMs)) return 0;
  const double index = 1.0 + std::floor(std::log(ms / kMinMs) / std::log(kGrowth));
  return static_cast<std::size_t>(std::min(index, static_cast<double>(kBuckets - 1)));
}

void LatencyHistogram::add(double ms) {
  if (std::isnan(ms)) return;
  ms = std::max(ms, 0.0);
  ++buckets_[bucket_of(ms)];
  ++count_;
  sum_ += ms;
  max_ = std::max(max_, ms);
}

double LatencyHistogram::percentile(double q) const {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += buckets_[b];
    if (seen < rank) continue;
    if (b == 0) return 0.0;
    // Bucket b spans [kMinMs * g^(b-1), kMinMs * g^b); never report beyond the max.
    const double middle = kMinMs * std::pow(kGrowth, static_cast<double>(b) - 0.5);
    return std::min(middle, max_);
  }
  return max_;
}

}  // namespace lungstream::server
