#include "frame_stats.h"

#include <algorithm>
#include <cmath>

namespace lungstream::viewer {
namespace {

// Nearest-rank percentiles; null for no samples.
nlohmann::json percentiles(std::vector<double> values) {
  if (values.empty()) return nullptr;
  std::sort(values.begin(), values.end());
  const auto at = [&](double p) {
    const std::size_t rank = std::size_t(std::ceil(p * double(values.size())));
    return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
  };
  return {{"p50", at(0.50)}, {"p99", at(0.99)}};
}

}  // namespace

nlohmann::json FrameStats::to_json() const {
  return {{"frames_rendered", frames_},
          {"render_ms", percentiles(render_ms_)},
          {"sample_ms", percentiles(sample_ms_)},
          {"depicts_to_submit_ms", percentiles(depicts_to_submit_ms_)},
          {"topology_changes", topology_changes_}};
}

}  // namespace lungstream::viewer
