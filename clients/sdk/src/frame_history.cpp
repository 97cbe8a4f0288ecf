#include "frame_history.h"

#include <algorithm>

namespace lungstream::sdk {

FrameHistory::FrameHistory(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 2)) {
  frames_.reserve(capacity_);
}

bool FrameHistory::add(std::shared_ptr<const Frame> frame) {
  if (!frame) return false;
  if (!frames_.empty() && frames_.back()->generation != frame->generation) frames_.clear();
  if (!frames_.empty() && frame->depicts_time_ns <= frames_.back()->depicts_time_ns) return false;
  if (frames_.size() == capacity_) frames_.erase(frames_.begin());
  frames_.push_back(std::move(frame));
  return true;
}

FrameHistory::Bracket FrameHistory::bracket(std::int64_t stream_time_ns) const {
  Bracket b;
  if (frames_.empty()) return b;
  const auto later = std::upper_bound(
      frames_.begin(), frames_.end(), stream_time_ns,
      [](std::int64_t t, const std::shared_ptr<const Frame>& f) { return t < f->depicts_time_ns; });
  b.frames_behind = static_cast<std::uint32_t>(frames_.end() - later);
  if (later != frames_.end()) b.after = *later;
  if (later != frames_.begin()) b.before = *(later - 1);
  if (frames_.size() >= 2) {
    b.before_newest = frames_[frames_.size() - 2];
    b.newest_interval_ns = frames_.back()->depicts_time_ns - b.before_newest->depicts_time_ns;
  }
  return b;
}

}  // namespace lungstream::sdk
