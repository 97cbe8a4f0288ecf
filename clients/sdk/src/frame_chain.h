// The chain of frames of one stream: holds frames that arrive out of order,
// decodes each once what it is predicted from is reconstructed, verifies its
// checksum, and says when the chain is broken and a keyframe is needed.
// No DDS and no threads here, so the policy is tested on its own.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lungstream/proto/stream_codec.h"

namespace lungstream::sdk {

struct ChainCounters {
  std::uint64_t decoded = 0, verified = 0, checksum_failures = 0, decode_errors = 0, gaps = 0,
                stale = 0, too_far_ahead = 0;
  // Frames of a seq another frame of that seq won (verified first), or
  // beyond kMaxCandidates for one seq: a forged frame never takes the real
  // one's place.
  std::uint64_t unchained = 0;
};

class FrameChain {
 public:
  using Clock = std::chrono::steady_clock;
  // Called for each verified frame, in seq order, with its reconstruction.
  using Deliver = std::function<void(const v1::Frame&, std::span<const std::int32_t> q)>;

  // At most this many frames wait for their reference; beyond it the oldest go.
  static constexpr std::size_t kMaxPending = 16;
  // Frames further than this ahead of the chain are refused (hostile seqs)
  // when the stream's rate is not known.
  static constexpr std::uint64_t kMaxAhead = 100000;
  // With a known rate, a frame may lie this many frames ahead of the newest
  // verified one, plus twice what the rate produced since it was verified.
  static constexpr std::uint64_t kAheadSlack = 120;
  // Frames kept for one seq (the real one and some forged ones).
  static constexpr std::size_t kMaxCandidates = 4;

  explicit FrameChain(std::chrono::milliseconds reorder_wait) : reorder_wait_(reorder_wait) {}

  // A new stream (or a restarted server): decoding starts again from a frame
  // that needs no reference. Frames already waiting are kept for the first
  // stream (a late joiner's keyframe may come before the StreamInfo) and
  // dropped when a stream replaces another. decoder may be null. All or
  // nothing: if the buffers cannot be allocated it throws and changes nothing.
  // frame_rate_hz is the stream's (0: not known).
  void reset(proto::StreamDecoder* decoder, double frame_rate_hz = 0.0);

  // Takes a frame of this stream (already parsed and matched by stream id),
  // unless it is stale or further ahead than the stream's rate allows.
  void offer(v1::Frame frame, Clock::time_point now = Clock::now());

  // Decodes every frame that can be, delivering the verified ones.
  void drain(Clock::time_point now, const Deliver& deliver);

  // Why a keyframe is needed now, if it is (the chain is broken or never
  // started and no keyframe is waiting).
  std::optional<v1::KeyframeRequest::Reason> keyframe_needed() const { return need_; }
  bool has_reference() const { return has_reference_; }
  std::uint64_t last_seq() const { return last_seq_; }
  const ChainCounters& counters() const { return counters_; }
  // The codec's message for the newest payload it refused.
  const std::string& last_error() const { return last_error_; }

 private:
  using Candidates = std::vector<v1::Frame>;  // the frames that claim one seq, in arrival order
  bool decodable(const v1::Frame& frame) const;
  bool any_decodable(const Candidates& candidates) const;
  // Whether seq lies too far ahead of the chain at `now`.
  bool too_far_ahead(std::uint64_t seq, Clock::time_point now) const;
  // Returns whether the frame verified.
  bool decode(const v1::Frame& frame, const Deliver& deliver, Clock::time_point now);
  void break_chain(v1::KeyframeRequest::Reason reason);

  std::chrono::milliseconds reorder_wait_;
  proto::StreamDecoder* decoder_ = nullptr;
  double frame_rate_hz_ = 0.0;
  std::map<std::uint64_t, Candidates> pending_;
  Clock::time_point last_verified_at_{};  // when last_seq_ was verified
  std::optional<Clock::time_point> waiting_since_;  // when the head frame started waiting
  HugePageVector<std::int32_t> reference_, scratch_;
  bool has_reference_ = false;       // reference_ holds frame last_seq_
  bool ever_reconstructed_ = false;  // last_seq_ means something (this stream)
  std::uint64_t last_seq_ = 0;
  std::optional<v1::KeyframeRequest::Reason> need_ = v1::KeyframeRequest::REASON_LATE_JOIN;
  ChainCounters counters_;
  std::string last_error_;
};

}  // namespace lungstream::sdk
