#include "keyframe_policy.h"

#include <algorithm>
#include <utility>

namespace lungstream::server {

KeyframePolicy::KeyframePolicy(std::uint32_t interval_frames)
    : interval_(std::max<std::uint32_t>(interval_frames, 1)) {}

KeyframePolicy::Reason KeyframePolicy::decide(std::uint64_t slot) {
  const bool requested = std::exchange(requested_, false);
  const bool forced = std::exchange(forced_, false);
  if (!last_keyframe_slot_) return Reason::first;
  if (slot - *last_keyframe_slot_ >= interval_) return Reason::scheduled;
  if (forced) return Reason::forced;
  if (requested) return Reason::requested;
  return Reason::none;
}

void KeyframePolicy::published(std::uint64_t slot, Reason reason) {
  if (is_keyframe(reason)) last_keyframe_slot_ = slot;
}

}  // namespace lungstream::server
