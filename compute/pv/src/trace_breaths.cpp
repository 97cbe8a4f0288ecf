#include "trace_breaths.h"

#include <algorithm>
#include <string>

namespace lungstream::pv::detail {
namespace {

std::vector<double> moving_average(const std::vector<double>& y, std::size_t half_window) {
  std::vector<double> prefix(y.size() + 1, 0.0);
  for (std::size_t i = 0; i < y.size(); ++i) prefix[i + 1] = prefix[i] + y[i];
  std::vector<double> out(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    const std::size_t lo = i >= half_window ? i - half_window : 0;
    const std::size_t hi = std::min(y.size(), i + half_window + 1);
    out[i] = (prefix[hi] - prefix[lo]) / double(hi - lo);
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * double(v.size() - 1))];
}

std::size_t lowest(const std::vector<double>& y, std::size_t from, std::size_t to) {
  return std::size_t(std::min_element(y.begin() + long(from), y.begin() + long(to)) - y.begin());
}

// Where an inhalation starts: the line through the samples where it passes
// 2% and 10% of the range above its trough (searched back from its rise, not
// before `from`), extended back to the trough. A fixed threshold alone would
// trail the onset, since the flow is lowest there.
std::size_t inhalation_onset(const std::vector<double>& t, const std::vector<double>& y,
                             double trough_ml, double range_ml, std::size_t from,
                             std::size_t rise) {
  auto first_above = [&](double level) {
    std::size_t i = rise;
    while (i > from && y[i - 1] > level) --i;
    return i;
  };
  const std::size_t low = first_above(trough_ml + 0.02 * range_ml);
  const std::size_t high = first_above(trough_ml + 0.10 * range_ml);
  if (high <= low || !(y[high] > y[low])) return low;
  const double onset_s = t[low] - (y[low] - trough_ml) * (t[high] - t[low]) / (y[high] - y[low]);
  return std::size_t(std::lower_bound(t.begin() + long(from), t.begin() + long(low), onset_s) -
                     t.begin());
}

}  // namespace

Result<TraceBreaths> find_breaths(const std::vector<double>& t, const std::vector<double>& v) {
  const double low = percentile(v, 0.05), high = percentile(v, 0.95);
  if (!(high - low > 0.0)) return invalid_argument("volume trace: the volume never changes");
  const double mid = 0.5 * (low + high), band = 0.15 * (high - low);
  TraceBreaths b;
  std::size_t last_fall = 0;
  bool above = v[0] > mid;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!above && v[i] > mid + band) above = true, b.rises.push_back(i);
    if (above && v[i] < mid - band) above = false, last_fall = i;
  }
  if (b.rises.size() < 2)
    return invalid_argument("volume trace: found " + std::to_string(b.rises.size()) +
                            " inhalation(s) through the middle of the volume range; need at "
                            "least two breaths");
  const double samples_per_breath =
      double(b.rises.back() - b.rises.front()) / double(b.rises.size() - 1);
  b.smooth = moving_average(v, std::max<std::size_t>(1, std::size_t(samples_per_breath / 40)));

  // Onsets and peaks are read on a lighter average, which moves them less.
  const std::vector<double> fine =
      moving_average(v, std::max<std::size_t>(1, std::size_t(samples_per_breath / 200)));
  std::vector<std::size_t> troughs;
  for (std::size_t k = 0; k < b.rises.size(); ++k) {
    const std::size_t from = k ? b.rises[k - 1] : 0;
    // At the trace's first sample the heavier average is one-sided, so a
    // trace that starts on its trough reads it on the lighter one.
    const std::size_t at = lowest(b.smooth, from, b.rises[k]);
    const double trough_ml = at == 0 ? fine[0] : b.smooth[at];
    troughs.push_back(inhalation_onset(t, fine, trough_ml, high - low, from, b.rises[k]));
  }
  // A trough after the last rise ends the last breath if the trace exhales again.
  const bool exhales_at_end = !above && last_fall > b.rises.back();
  if (exhales_at_end) troughs.push_back(lowest(b.smooth, last_fall, v.size()));
  // The first trough starts a whole breath if the trace exhaled into it or it
  // lies at the bottom of the range, the last if the trace rises out of it or
  // it lies at the bottom; otherwise the trace cut that breath.
  const double bottom = low + 0.1 * (high - low);
  const double before_first =
      *std::max_element(b.smooth.begin(), b.smooth.begin() + long(troughs.front()) + 1);
  const bool first_is_whole =
      b.smooth[troughs.front()] <= bottom || before_first > b.smooth[troughs.front()] + band;
  const bool last_is_whole =
      exhales_at_end && (troughs.back() + 1 < v.size() || b.smooth[troughs.back()] <= bottom);
  const std::size_t first = first_is_whole ? 0 : 1;
  const std::size_t end = exhales_at_end && !last_is_whole ? troughs.size() - 1 : troughs.size();
  // Onsets are searched back to the previous rise, so two can meet there; a
  // breath needs samples of its own.
  for (std::size_t k = first; k < end; ++k)
    if (b.starts.empty() || troughs[k] > b.starts.back() + 1) b.starts.push_back(troughs[k]);
  for (std::size_t k = 0; k + 1 < b.starts.size(); ++k) {
    const auto peak =
        std::max_element(fine.begin() + long(b.starts[k]), fine.begin() + long(b.starts[k + 1]));
    b.peaks.push_back(std::size_t(peak - fine.begin()));
  }
  if (b.peaks.empty()) b.starts.clear();
  return b;
}

}  // namespace lungstream::pv::detail
