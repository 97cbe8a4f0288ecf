// The unit vertex normals of the frames sample() blends, each computed once
// per frame in the stream's frame (LPS, its own winding), so a sample with
// normals only blends and rotates them as it does the positions. Until a
// sample asks for normals nothing is computed; from then on each frame added
// gets its normals on the thread that adds it (the client's worker), until
// kKept frames arrive with no sample asking (the app stopped wanting them:
// 7 ms a frame at 1M vertices is not spent for nothing); a sample computes
// only those it finds missing.
#pragma once

#include <atomic>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "lungstream/sdk/stream.h"
#include "normals.h"

namespace lungstream::sdk {

class FrameNormals {
 public:
  using Normals = std::shared_ptr<const std::vector<float>>;
  // The frames kept: as many as FrameHistory keeps, and one more in flight.
  static constexpr std::size_t kKept = 13;

  // The frame's normals, computed now when missing. Null for a frame without
  // a stream (no topology). Safe from any thread.
  Normals of(const std::shared_ptr<const Frame>& frame);
  // A new frame: its normals are computed while samples ask for them.
  void added(const std::shared_ptr<const Frame>& frame);
  // Frames whose normals were computed so far (for tests and stats).
  std::size_t computed() const { return computed_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    std::shared_ptr<const Frame> frame;
    std::shared_ptr<std::vector<float>> normals;
  };
  // The topology's vertex-to-triangle table, made once per stream.
  std::shared_ptr<const VertexNormals> topology_of(const std::shared_ptr<const StreamDescription>& stream,
                                                   std::size_t vertices);
  Normals cached(const Frame* frame);
  Normals compute(const std::shared_ptr<const Frame>& frame);
  // A buffer for `floats` normals: one a dropped frame no longer needs when
  // there is one (a fresh one costs a page fault a page), else a new one.
  std::shared_ptr<std::vector<float>> buffer(std::size_t floats);

  // Frames added since a sample last asked; eager while at most kKept.
  std::atomic<std::size_t> added_since_asked_{kKept + 1};
  std::atomic<std::size_t> computed_{0};
  std::mutex mutex_;  // guards what follows; never held while computing
  std::shared_ptr<const StreamDescription> stream_;
  std::shared_ptr<const VertexNormals> topology_;
  std::deque<Entry> kept_;  // newest last
  std::vector<std::shared_ptr<std::vector<float>>> spare_;
};

}  // namespace lungstream::sdk
