#include "replay_feed.h"

#include <cmath>

namespace lungstream::server {

Result<ReplayFeed> ReplayFeed::open(const std::string& path, bool loop) {
  auto samples = pv::read_breath_trace_csv(path);
  if (!samples) return samples.error();
  return ReplayFeed(std::move(samples).value(), loop);
}

ReplayFeed::ReplayFeed(std::vector<pv::BreathSample> samples, bool loop)
    : samples_(std::move(samples)), loop_(loop) {
  // The reader returns at least one sample.
  const double span = samples_.back().time_s - samples_.front().time_s;
  const double interval = samples_.size() > 1 ? span / static_cast<double>(samples_.size() - 1) : 0.01;
  period_s_ = span + interval;
}

void ReplayFeed::start(std::int64_t start_ns) {
  start_ns_ = start_ns;
  next_ = 0;
  loops_ = 0;
}

std::int64_t ReplayFeed::due_ns(std::size_t index) const {
  const double since_s = samples_[index].time_s - samples_.front().time_s +
                         static_cast<double>(loops_) * period_s_;
  return start_ns_ + static_cast<std::int64_t>(std::llround(since_s * 1e9));
}

void ReplayFeed::due(std::int64_t now_ns, std::vector<TimedSample>& out) {
  out.clear();
  const auto now = std::chrono::steady_clock::now();
  while (next_ < samples_.size() && due_ns(next_) <= now_ns) {
    TimedSample t;
    t.time_ns = due_ns(next_);
    // It arrived when it fell due, not when the frame loop came for it.
    t.arrived = now - std::chrono::nanoseconds(now_ns - t.time_ns);
    t.sample = samples_[next_];
    out.push_back(t);
    if (++next_ == samples_.size() && loop_) {
      next_ = 0;
      ++loops_;
    }
  }
}

double ReplayFeed::offset_s() const {
  return static_cast<double>(start_ns_) / 1e9 - samples_.front().time_s;
}

}  // namespace lungstream::server
