#include "clock_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace lungstream::sdk {

ClockFilter::Sample ClockFilter::sample_of(const TimeExchange& x) {
  // Halved before adding: each difference may be near an epoch's size.
  const std::int64_t offset = (x.t2 - x.t1) / 2 + (x.t3 - x.t4) / 2;
  const std::int64_t delay = (x.t4 - x.t1) - (x.t3 - x.t2);
  return {offset, delay, x.t1 + (x.t4 - x.t1) / 2};
}

// The true offset lies within half a sample's round trip of the sample's
// offset (all of the delay on one leg at worst), so a sample further than
// that from the line, by a margin of the line's own uncertainty, is not
// explained by queueing.
bool ClockFilter::off_the_line(const Sample& s) const {
  const double predicted = static_cast<double>(estimate_.offset_ns) +
                           estimate_.drift_ppm * 1e-6 *
                               static_cast<double>(s.mid_ns - estimate_.reference_client_ns);
  const double limit = static_cast<double>(std::max(kMinJumpNs, 4 * estimate_.uncertainty_ns) +
                                           s.delay_ns / 2);
  return std::abs(static_cast<double>(s.offset_ns) - predicted) > limit;
}

// A jump moves every later sample by the same amount; a burst of queueing
// does not agree with itself.
bool ClockFilter::suspects_agree() const {
  const auto [lo, hi] = std::minmax_element(
      suspects_.begin(), suspects_.end(),
      [](const Sample& a, const Sample& b) { return a.offset_ns < b.offset_ns; });
  std::int64_t widest = 0;
  for (const Sample& s : suspects_) widest = std::max(widest, s.delay_ns);
  return hi->offset_ns - lo->offset_ns <= widest + kMinJumpNs;
}

bool ClockFilter::add(const TimeExchange& exchange) {
  const Sample s = sample_of(exchange);
  if (estimate_.valid && off_the_line(s)) {
    suspects_.push_back(s);
    if (!suspects_agree()) suspects_.erase(suspects_.begin(), suspects_.end() - 1);
    if (suspects_.size() < kJumpExchanges) return false;
    window_.assign(suspects_.begin(), suspects_.end());
    suspects_.clear();
    ++jumps_;
    refit();
    return true;
  }
  suspects_.clear();
  window_.push_back(s);
  if (window_.size() > kWindow) window_.pop_front();
  refit();
  return false;
}

void ClockFilter::refit() {
  std::vector<Sample> best(window_.begin(), window_.end());
  std::sort(best.begin(), best.end(),
            [](const Sample& a, const Sample& b) { return a.delay_ns < b.delay_ns; });
  const std::size_t n = best.size();
  best.resize(std::clamp(n / 2, std::min<std::size_t>(n, 3), kBest));
  const Sample& lowest = best.front();
  const std::int64_t reference = window_.back().mid_ns;

  // Least squares around the lowest-delay sample, in doubles that stay small.
  double mean_x = 0, mean_y = 0;
  std::int64_t first = best.front().mid_ns, last = first;
  for (const Sample& b : best) {
    mean_x += static_cast<double>(b.mid_ns - reference);
    mean_y += static_cast<double>(b.offset_ns - lowest.offset_ns);
    first = std::min(first, b.mid_ns);
    last = std::max(last, b.mid_ns);
  }
  mean_x /= static_cast<double>(best.size());
  mean_y /= static_cast<double>(best.size());
  double slope = 0;
  if (last - first >= kMinDriftSpanNs) {
    double sxy = 0, sxx = 0;
    for (const Sample& b : best) {
      const double dx = static_cast<double>(b.mid_ns - reference) - mean_x;
      sxy += dx * (static_cast<double>(b.offset_ns - lowest.offset_ns) - mean_y);
      sxx += dx * dx;
    }
    slope = std::clamp(sxy / sxx, -kMaxDriftPpm * 1e-6, kMaxDriftPpm * 1e-6);
  }
  // Without a drift fit the lowest-delay sample is the estimate (NTP); with
  // one, the line through the best samples at the reference instant.
  const double at_reference = slope == 0 ? 0.0 : mean_y - slope * mean_x;
  double spread = 0;
  for (const Sample& b : best) {
    const double fitted = at_reference + slope * static_cast<double>(b.mid_ns - reference);
    spread = std::max(spread, std::abs(static_cast<double>(b.offset_ns - lowest.offset_ns) - fitted));
  }
  estimate_.valid = window_.size() >= kValidAfter;
  estimate_.offset_ns = lowest.offset_ns + std::llround(at_reference);
  estimate_.drift_ppm = slope * 1e6;
  estimate_.round_trip_ns = lowest.delay_ns;
  // Half the lowest round trip bounds the lowest sample's own error; the
  // spread of the best samples around the line bounds what the fit adds.
  estimate_.uncertainty_ns = lowest.delay_ns / 2 + std::llround(spread);
  estimate_.reference_client_ns = reference;
  estimate_.samples = window_.size();
}

}  // namespace lungstream::sdk
