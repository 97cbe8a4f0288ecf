#include "playout_delay.h"

#include <algorithm>

namespace lungstream::sdk {

PlayoutDelay::PlayoutDelay(std::int64_t fixed_ns)
    : fixed_ns_(std::max<std::int64_t>(fixed_ns, 0)), delay_ns_(fixed_ns_ > 0 ? fixed_ns_ : kInitialNs) {
  lateness_.reserve(kWindow);
}

void PlayoutDelay::observe(std::int64_t lateness_ns, std::int64_t interval_ns) {
  if (!adaptive() || lateness_ns > kMaxLatenessNs) return;
  if (interval_ns > 0) interval_ns_ = interval_ns;
  if (lateness_.size() < kWindow) {
    lateness_.push_back(lateness_ns);
  } else {
    lateness_[next_] = lateness_ns;
    next_ = (next_ + 1) % kWindow;
  }
  const std::int64_t wanted = wanted_ns();
  // The first frames set it outright: the initial guess is only a guess.
  if (!seen_ || wanted > delay_ns_) {
    seen_ = true;
    delay_ns_ = wanted;
    asked_less_ = 0;
  } else if (wanted < delay_ns_) {
    most_asked_ns_ = asked_less_ == 0 ? wanted : std::max(most_asked_ns_, wanted);
    if (++asked_less_ >= kFallAfter) {
      delay_ns_ = most_asked_ns_;
      asked_less_ = 0;
    }
  } else {
    asked_less_ = 0;
  }
}

std::int64_t PlayoutDelay::wanted_ns() const {
  std::vector<std::int64_t> sorted = lateness_;
  const std::size_t k = (sorted.size() * 99) / 100;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  const std::int64_t raw = std::max<std::int64_t>(sorted[k], 0) + interval_ns_ + kMarginNs;
  return std::min((raw + kStepNs - 1) / kStepNs * kStepNs, kMaxNs);
}

}  // namespace lungstream::sdk
