#include "frame_chain.h"

#include <algorithm>
#include <cmath>

namespace lungstream::sdk {
namespace {

// Decodable from the StreamInfo alone: a keyframe, or a frame from the basis.
bool independent(const v1::Frame& frame) {
  return frame.kind() == v1::FRAME_KIND_KEYFRAME || frame.predicted_from() == frame.seq();
}

bool any_independent(const std::vector<v1::Frame>& candidates) {
  return std::any_of(candidates.begin(), candidates.end(), independent);
}

}  // namespace

void FrameChain::reset(proto::StreamDecoder* decoder, double frame_rate_hz) {
  // The frames of a stream that is replaced (a restarted server) would be
  // mistaken for the new stream's frames of the same seq; a first stream
  // keeps what came before its StreamInfo.
  // The buffers first: if they cannot be had, the chain stays as it was.
  // Touched now, so the first frame does not pay for the page faults.
  const std::size_t values = decoder != nullptr ? std::size_t{decoder->vertex_count()} * 3 : 0;
  HugePageVector<std::int32_t> reference(values, 0), scratch(values, 0);
  if (decoder_ != nullptr) pending_.clear();
  decoder_ = decoder;
  // A hostile or absurd rate must not open the window wide: at most 1 kHz.
  frame_rate_hz_ = std::isfinite(frame_rate_hz) ? std::clamp(frame_rate_hz, 0.0, 1000.0) : 0.0;
  has_reference_ = false;
  ever_reconstructed_ = false;
  last_seq_ = 0;
  waiting_since_.reset();
  need_ = v1::KeyframeRequest::REASON_LATE_JOIN;
  reference_.swap(reference);
  scratch_.swap(scratch);
}

bool FrameChain::too_far_ahead(std::uint64_t seq, Clock::time_point now) const {
  if (!ever_reconstructed_ || seq <= last_seq_) return false;
  const std::uint64_t ahead = seq - last_seq_;
  if (frame_rate_hz_ <= 0.0) return ahead > kMaxAhead;
  const double since_s =
      std::max(0.0, std::chrono::duration<double>(now - last_verified_at_).count());
  const double allowed = static_cast<double>(kAheadSlack) + 2.0 * frame_rate_hz_ * since_s;
  return static_cast<double>(ahead) > allowed;
}

void FrameChain::offer(v1::Frame frame, Clock::time_point now) {
  if (ever_reconstructed_ && frame.seq() <= last_seq_) {
    ++counters_.stale;
    return;
  }
  if (too_far_ahead(frame.seq(), now)) {
    ++counters_.too_far_ahead;
    return;
  }
  Candidates& candidates = pending_[frame.seq()];
  if (candidates.size() >= kMaxCandidates) {
    ++counters_.unchained;
  } else {
    candidates.push_back(std::move(frame));
  }
  if (pending_.size() > kMaxPending) {
    // Drop the oldest seq whose frames all need another; a seq that can
    // start a chain goes last.
    auto victim = std::find_if(pending_.begin(), pending_.end(),
                               [](const auto& entry) { return !any_independent(entry.second); });
    pending_.erase(victim != pending_.end() ? victim : pending_.begin());
  }
}

bool FrameChain::decodable(const v1::Frame& frame) const {
  return independent(frame) || (has_reference_ && frame.predicted_from() == last_seq_);
}

bool FrameChain::any_decodable(const Candidates& candidates) const {
  return std::any_of(candidates.begin(), candidates.end(),
                     [this](const v1::Frame& f) { return decodable(f); });
}

void FrameChain::drain(Clock::time_point now, const Deliver& deliver) {
  while (decoder_ != nullptr && !pending_.empty()) {
    const auto head = pending_.begin();
    if (ever_reconstructed_ && head->first <= last_seq_) {
      counters_.stale += head->second.size();
      pending_.erase(head);
      continue;
    }
    if (any_decodable(head->second)) {
      // The frames of this seq in arrival order until one verifies; a
      // forged one that fails is counted and the real one still chains.
      waiting_since_.reset();
      const Candidates candidates = std::move(head->second);
      pending_.erase(head);
      bool verified = false;
      for (const v1::Frame& frame : candidates) {
        if (verified || !decodable(frame)) {
          ++counters_.unchained;
          continue;
        }
        verified = decode(frame, deliver, now);
      }
      continue;
    }
    // A later frame that needs nothing earlier: what lies before it is lost.
    const auto next_start =
        std::find_if(std::next(head), pending_.end(),
                     [](const auto& entry) { return any_independent(entry.second); });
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

bool FrameChain::decode(const v1::Frame& frame, const Deliver& deliver, Clock::time_point now) {
  const Result<codec::StreamDecoder::Decoded> decoded = decoder_->decode(frame, reference_, scratch_);
  if (!decoded) {
    // Dropped; a frame predicted from it will find its reference missing.
    ++counters_.decode_errors;
    need_ = v1::KeyframeRequest::REASON_DECODE_ERROR;
    last_error_ = decoded.error().message;
    return false;
  }
  ++counters_.decoded;
  if (!decoded->checksum_matches) {
    ++counters_.checksum_failures;
    need_ = v1::KeyframeRequest::REASON_CHECKSUM_MISMATCH;
    return false;
  }
  ++counters_.verified;
  if (ever_reconstructed_ && frame.seq() != last_seq_ + 1) ++counters_.gaps;
  std::swap(reference_, scratch_);
  last_seq_ = frame.seq();
  last_verified_at_ = now;
  has_reference_ = ever_reconstructed_ = true;
  need_.reset();
  // Frames that came before the chain started may lie absurdly far ahead.
  while (!pending_.empty() && too_far_ahead(pending_.rbegin()->first, last_verified_at_)) {
    counters_.too_far_ahead += pending_.rbegin()->second.size();
    pending_.erase(std::prev(pending_.end()));
  }
  deliver(frame, reference_);
  return true;
}

void FrameChain::break_chain(v1::KeyframeRequest::Reason reason) {
  has_reference_ = false;
  need_ = reason;
}

}  // namespace lungstream::sdk
