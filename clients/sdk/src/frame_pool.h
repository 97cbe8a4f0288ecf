// Recycles the vertex buffers of handed-out frames: a frame the application
// lets go returns to the pool, so a steady stream allocates (and faults in)
// no new memory per frame.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "lungstream/sdk/client.h"

namespace lungstream::sdk {

class FramePool : public std::enable_shared_from_this<FramePool> {
 public:
  // Frames kept for reuse; more than this in the application's hands are
  // simply freed when they come back.
  static constexpr std::size_t kKept = 4;

  // The room for the kept frames is made now: giving a frame back happens in
  // a shared_ptr deleter, which must not allocate (nor throw).
  FramePool() { free_.reserve(kKept); }

  // A frame whose positions_mm holds `floats` values (contents unspecified).
  std::shared_ptr<Frame> acquire(std::size_t floats) {
    std::unique_ptr<Frame> frame;
    {
      const std::lock_guard lock(mutex_);
      if (!free_.empty()) {
        frame = std::move(free_.back());
        free_.pop_back();
      }
    }
    if (!frame) frame = std::make_unique<Frame>();
    frame->positions_mm.resize(floats);
    return {frame.release(), [pool = weak_from_this()](Frame* f) {
              std::unique_ptr<Frame> owned(f);
              if (const auto p = pool.lock()) p->give_back(std::move(owned));
            }};
  }

 private:
  void give_back(std::unique_ptr<Frame> frame) {
    frame->stream.reset();
    const std::lock_guard lock(mutex_);
    if (free_.size() < kKept) free_.push_back(std::move(frame));
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<Frame>> free_;
};

}  // namespace lungstream::sdk
