// One frame, from the breathing clock to an encoded Frame message: sample the
// PV timeline, find the model's scalar for that volume, deform and quantize on
// the stream's grid (the deformer does both, on the CPU or the GPU), encode as
// a keyframe or predicted from the previous frame this pipeline produced.
//
// The deformer comes from vulkan::make_deformer (cpu, vulkan or auto), through
// the Deformer contract alone. start_ahead() submits the next slot's frame as
// soon as this one is out, so a backend that works at submit (the GPU) runs
// while the server waits for that slot; a frame whose scalar differs from the
// one submitted (a skipped slot, a breathing change) is submitted afresh.
//
// Contract: create returns the factory's or the timeline's Error, or
// invalid_argument when the breathing reaches volumes the model cannot
// (checked over a whole breath up front, so produce() does not fail on it).
// produce() allocates only the Frame message; buffers are made at create.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/deform/deform.h"
#include "lungstream/proto/stream_codec.h"
#include "lungstream/pv/pv.h"
#include "stream_model.h"

namespace lungstream::server {

struct StageTimes {
  // deform_ms: how long this frame waited for the deformer's positions and
  // integers (near 0 on the GPU when it was submitted ahead); quantize_ms:
  // copying the previous frame's integers out of the deformer, which only a
  // frame submitted afresh needs (0 otherwise: the codec reads them in place).
  double deform_ms = 0, quantize_ms = 0, encode_ms = 0;
  bool prefetched = false;  // the deformer had it from start_ahead()
};

// The frame of one slot of the stream's clock.
struct FrameSlot {
  std::uint64_t seq = 0;
  double time_s = 0.0;               // breathing clock: seconds since the stream's first slot
  std::int64_t depicts_time_ns = 0;  // the same instant on the server clock (Frame.depicts_time_ns)
  bool keyframe = false;             // the keyframe policy's decision
  // A live source's breathing for this frame; empty: the pipeline's timeline at time_s.
  std::optional<pv::BreathingSample> breath;
};

struct ProducedFrame {
  v1::Frame frame;  // everything filled in but server_time_ns (set when it is published)
  StageTimes times;
};

class FramePipeline {
 public:
  // `model` must outlive the pipeline. The deformer's grid is the model's.
  static Result<std::unique_ptr<FramePipeline>> create(const StreamModel& model,
                                                       deform::DeformerOptions deformer,
                                                       std::string stream_id,
                                                       const pv::Patient& patient);
  ~FramePipeline();

  std::string_view backend() const;

  // Switches the breathing at breathing-clock time now_s, keeping the
  // position within the breath (the same fraction of the new period).
  // Errors: the timeline's, or volumes the model cannot reach.
  Status set_patient(const pv::Patient& patient, double now_s);
  // Whether set_patient would accept the patient (nothing changes).
  Status check_patient(const pv::Patient& patient) const;

  // The frame of `slot`: a keyframe when slot.keyframe, otherwise predicted
  // from the last frame produced. Errors: a predicted frame asked for before
  // any frame was produced, a failing codec or deformer (broken invariants
  // of our own pipeline).
  Result<ProducedFrame> produce(const FrameSlot& slot);
  // Submits the frame expected at time_s to the deformer, so it is ready when
  // produce() asks for it. Called once the previous frame is out, it never
  // competes with encoding (which matters where the "GPU" shares the CPU, as
  // lavapipe does). Errors: the deformer's.
  Status start_ahead(double time_s);
  // The same for a frame expected to show `breath` (a live source's).
  Status start_ahead(const pv::BreathingSample& breath);

 private:
  FramePipeline() = default;
  // The breathing at time_s on the stream's clock, and the model's scalar for it.
  pv::BreathingSample sample_at(double time_s) const;
  Result<double> scalar_for(const pv::BreathingSample& sample) const;
  struct Submitted {
    std::uint64_t ticket = 0;
    double scalar = 0.0;
    std::uint64_t index = 0;  // how many submits this pipeline made before it
  };
  // Submits the frame of `scalar`, first copying the reference into
  // kept_reference_ when this submit would expire the deformer's view of it
  // (a frame's views last until the frame two submits later); the copy's time
  // goes to times->quantize_ms.
  Result<Submitted> submit(double scalar, StageTimes* times);
  struct Deformed {
    std::span<const std::int32_t> quantized;  // the deformer's view
    std::uint64_t index = 0;                  // its submit's, as Submitted::index
  };
  Result<Deformed> deform_and_quantize(double scalar, StageTimes& times);

  const StreamModel* model_ = nullptr;
  std::unique_ptr<deform::Deformer> deformer_;
  std::unique_ptr<pv::BreathingTimeline> timeline_;
  double breath_origin_s_ = 0.0;  // stream time at which timeline_ took over
  double breath_offset_s_ = 0.0;  // timeline_ time at breath_origin_s_
  std::unique_ptr<proto::StreamEncoder> encoder_;
  std::uint64_t submits_ = 0;
  // The last frame produced: the deformer's view (reference_in_deformer_,
  // from the submit numbered reference_index_) or kept_reference_.
  std::span<const std::int32_t> reference_;
  std::uint64_t reference_index_ = 0;
  bool reference_in_deformer_ = false;
  std::vector<std::int32_t> kept_reference_;
  std::uint64_t reference_seq_ = 0;
  bool has_reference_ = false;
  std::optional<Submitted> ahead_;  // the frame start_ahead() submitted
};

}  // namespace lungstream::server
