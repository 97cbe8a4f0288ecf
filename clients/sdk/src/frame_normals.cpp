#include "frame_normals.h"

#include <algorithm>

namespace lungstream::sdk {

FrameNormals::Normals FrameNormals::of(const std::shared_ptr<const Frame>& frame) {
  added_since_asked_.store(0, std::memory_order_relaxed);
  if (Normals n = cached(frame.get())) return n;
  return compute(frame);
}

void FrameNormals::added(const std::shared_ptr<const Frame>& frame) {
  if (added_since_asked_.fetch_add(1, std::memory_order_relaxed) < kKept) compute(frame);
}

FrameNormals::Normals FrameNormals::cached(const Frame* frame) {
  const std::lock_guard lock(mutex_);
  const auto it = std::find_if(kept_.begin(), kept_.end(), [&](const Entry& e) { return e.frame.get() == frame; });
  return it == kept_.end() ? nullptr : it->normals;
}

std::shared_ptr<const VertexNormals> FrameNormals::topology_of(const std::shared_ptr<const StreamDescription>& stream,
                                                               std::size_t vertices) {
  const std::lock_guard lock(mutex_);
  if (stream_ != stream || topology_->vertices() != vertices) {
    // Another stream: the frames kept belong to the old one.
    kept_.clear();
    spare_.clear();
    topology_.reset();
    stream_ = stream;
    topology_ = std::make_shared<const VertexNormals>(stream->indices, vertices);
  }
  return topology_;
}

FrameNormals::Normals FrameNormals::compute(const std::shared_ptr<const Frame>& frame) {
  if (!frame || !frame->stream) return nullptr;
  const std::shared_ptr<const VertexNormals> topology = topology_of(frame->stream, frame->positions_mm.size() / 3);
  thread_local std::vector<float> scratch;  // face normals, reused by this thread
  std::shared_ptr<std::vector<float>> normals = buffer(frame->positions_mm.size());
  topology->compute(frame->positions_mm.data(), false, normals->data(), scratch);
  computed_.fetch_add(1, std::memory_order_relaxed);
  const std::lock_guard lock(mutex_);
  const bool known = std::any_of(kept_.begin(), kept_.end(), [&](const Entry& e) { return e.frame == frame; });
  if (stream_ == frame->stream && !known) {
    kept_.push_back({frame, normals});
    if (kept_.size() > kKept) {
      // Reused once no sample holds it any more (checked when taken).
      if (spare_.size() < 2) spare_.push_back(std::move(kept_.front().normals));
      kept_.pop_front();
    }
  }
  return normals;
}

std::shared_ptr<std::vector<float>> FrameNormals::buffer(std::size_t floats) {
  {
    const std::lock_guard lock(mutex_);
    for (auto it = spare_.begin(); it != spare_.end(); ++it) {
      if (it->use_count() != 1 || (*it)->size() != floats) continue;
      std::shared_ptr<std::vector<float>> reused = std::move(*it);
      spare_.erase(it);
      return reused;
    }
    std::erase_if(spare_, [&](const auto& b) { return b->size() != floats; });
  }
  return std::make_shared<std::vector<float>>(floats);
}

}  // namespace lungstream::sdk
