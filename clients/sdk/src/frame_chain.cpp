#include "frame_chain.h"

#include <algorithm>

namespace lungstream::sdk {
namespace {

// Decodable from the StreamInfo alone: a keyframe, or a frame from the basis.
bool independent(const v1::Frame& frame) {
  return frame.kind() == v1::FRAME_KIND_KEYFRAME || frame.predicted_from() == frame.seq();
}

}  // namespace

void FrameChain::reset(proto::StreamDecoder* decoder) {
  // The frames of a stream that is replaced (a restarted server) would be
  // mistaken for the new stream's frames of the same seq; a first stream
  // keeps what came before its StreamInfo.
  // The buffers first: if they cannot be had, the chain stays as it was.
  // Touched now, so the first frame does not pay for the page faults.
  const std::size_t values = decoder != nullptr ? std::size_t{decoder->vertex_count()} * 3 : 0;
  HugePageVector<std::int32_t> reference(values, 0), scratch(values, 0);
  if (decoder_ != nullptr) pending_.clear();
  decoder_ = decoder;
  has_reference_ = false;
  ever_reconstructed_ = false;
  last_seq_ = 0;
  waiting_since_.reset();
  need_ = v1::KeyframeRequest::REASON_LATE_JOIN;
  reference_.swap(reference);
  scratch_.swap(scratch);
}

void FrameChain::offer(v1::Frame frame) {
  if (ever_reconstructed_ && frame.seq() <= last_seq_) {
    ++counters_.stale;
    return;
  }
  if (ever_reconstructed_ && frame.seq() - last_seq_ > kMaxAhead) {
    ++counters_.too_far_ahead;
    return;
  }
  const std::uint64_t seq = frame.seq();
  pending_.try_emplace(seq, std::move(frame));  // the first sample of a seq wins
  if (pending_.size() > kMaxPending) {
    // Drop the oldest frame that needs another; a frame that starts a chain
    // goes last.
    auto victim = std::find_if(pending_.begin(), pending_.end(),
                               [](const auto& entry) { return !independent(entry.second); });
    pending_.erase(victim != pending_.end() ? victim : pending_.begin());
  }
}

bool FrameChain::decodable(const v1::Frame& frame) const {
  return independent(frame) || (has_reference_ && frame.predicted_from() == last_seq_);
}

void FrameChain::drain(Clock::time_point now, const Deliver& deliver) {
  while (decoder_ != nullptr && !pending_.empty()) {
    const auto head = pending_.begin();
    if (ever_reconstructed_ && head->first <= last_seq_) {
      ++counters_.stale;
      pending_.erase(head);
      continue;
    }
    if (decodable(head->second)) {
      waiting_since_.reset();
      const v1::Frame frame = std::move(head->second);
      pending_.erase(head);
      decode(frame, deliver);
      continue;
    }
    // A later frame that needs nothing earlier: what lies before it is lost.
    const auto next_start = std::find_if(std::next(head), pending_.end(),
                                         [](const auto& entry) { return independent(entry.second); });
    if (next_start != pending_.end()) {
      waiting_since_.reset();
      pending_.erase(head, next_start);
      continue;
    }
    if (!has_reference_) break;  // waiting for a keyframe; need_ says so
    // The reference may still be on its way (the topics are not ordered
    // with each other); past reorder_wait it is lost.
    if (!waiting_since_) waiting_since_ = now;
    if (now - *waiting_since_ < reorder_wait_) break;
    waiting_since_.reset();
    break_chain(v1::KeyframeRequest::REASON_MISSING_FRAME);
  }
}

void FrameChain::decode(const v1::Frame& frame, const Deliver& deliver) {
  const Result<codec::StreamDecoder::Decoded> decoded = decoder_->decode(frame, reference_, scratch_);
  if (!decoded) {
    // Dropped; a frame predicted from it will find its reference missing.
    ++counters_.decode_errors;
    need_ = v1::KeyframeRequest::REASON_DECODE_ERROR;
    last_error_ = decoded.error().message;
    return;
  }
  ++counters_.decoded;
  if (!decoded->checksum_matches) {
    ++counters_.checksum_failures;
    need_ = v1::KeyframeRequest::REASON_CHECKSUM_MISMATCH;
    return;
  }
  ++counters_.verified;
  if (ever_reconstructed_ && frame.seq() != last_seq_ + 1) ++counters_.gaps;
  std::swap(reference_, scratch_);
  last_seq_ = frame.seq();
  has_reference_ = ever_reconstructed_ = true;
  need_.reset();
  // Frames that came before the chain started may lie absurdly far ahead.
  while (!pending_.empty() && pending_.rbegin()->first - last_seq_ > kMaxAhead) {
    pending_.erase(std::prev(pending_.end()));
    ++counters_.too_far_ahead;
  }
  deliver(frame, reference_);
}

void FrameChain::break_chain(v1::KeyframeRequest::Reason reason) {
  has_reference_ = false;
  need_ = reason;
}

}  // namespace lungstream::sdk
