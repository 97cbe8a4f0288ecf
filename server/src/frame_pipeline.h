// One frame, from the breathing clock to an encoded Frame message: sample the
// PV timeline, find the model's scalar for that volume, deform, quantize on
// the stream's grid, encode as a keyframe or predicted from the previous
// frame this pipeline produced.
//
// The deformer comes from vulkan::make_deformer (cpu, vulkan or auto). On the
// Vulkan backend the GPU's own quantized integers are used (the shaders
// quantize exactly, in float64); on the CPU the positions go through
// codec::quantize. On the GPU, start_ahead() lets the next frame's
// deformation run while the server waits for that frame's slot; a frame whose
// scalar differs from the one started (a skipped slot, a breathing change) is
// deformed afresh.
//
// Contract: create returns the factory's or the timeline's Error, or
// invalid_argument when the breathing reaches volumes the model cannot
// (checked over a whole breath up front, so produce() does not fail on it).
// produce() allocates only the Frame message; buffers are made at create.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "control.h"
#include "lungstream/codec/codec.h"
#include "lungstream/proto/stream_codec.h"
#include "lungstream/deform/deform.h"
#include "lungstream/pv/pv.h"
#include "stream_model.h"

namespace lungstream::vulkan {
class VulkanDeformer;
}

namespace lungstream::server {

struct DeformerSettings {
  deform::Backend backend = deform::Backend::automatic;
  std::string gpu;
  unsigned threads = 0;
};

struct StageTimes {
  // deform_ms: how long this frame waited for its deformation (on the GPU,
  // near 0 when it was started during the previous frame).
  double deform_ms = 0, quantize_ms = 0, encode_ms = 0;
  bool prefetched = false;  // its GPU work was started by start_ahead()
};

struct ProducedFrame {
  v1::Frame frame;  // everything filled in but nothing published
  StageTimes times;
};

class FramePipeline {
 public:
  // `model` must outlive the pipeline.
  static Result<std::unique_ptr<FramePipeline>> create(const StreamModel& model,
                                                       const DeformerSettings& deformer,
                                                       std::string stream_id,
                                                       const pv::Patient& patient);
  ~FramePipeline();

  std::string_view backend() const;
  bool gpu_quantizes() const { return vulkan_ != nullptr; }

  // Switches the breathing at breathing-clock time now_s, keeping the
  // position within the breath (the same fraction of the new period).
  // Errors: the timeline's, or volumes the model cannot reach.
  Status set_patient(const pv::Patient& patient, double now_s);
  // Whether set_patient would accept the patient (nothing changes).
  Status check_patient(const pv::Patient& patient) const;

  // Frame `seq` at time_s on the breathing clock (seconds since the stream
  // started). A keyframe when `keyframe` or when there is no reference yet;
  // otherwise predicted from the last frame produced. Errors: a failing
  // codec or deformer (broken invariants of our own pipeline).
  Result<ProducedFrame> produce(std::uint64_t seq, double time_s, bool keyframe);
  // Starts the GPU on the frame expected at time_s, so it is ready when
  // produce() asks for it; nothing on the CPU backend. Called once this frame
  // is out, it never competes with encoding (which matters where the "GPU"
  // shares the CPU, as lavapipe does). Errors: the GPU's.
  Status start_ahead(double time_s);
  // Forgets the reference, so the next frame is a keyframe (after a frame
  // that did not reach the clients).
  void drop_reference() { has_reference_ = false; }

 private:
  FramePipeline() = default;
  // The breathing at time_s on the stream's clock, and the model's scalar for it.
  pv::BreathingSample sample_at(double time_s) const;
  Result<double> scalar_for(const pv::BreathingSample& sample) const;
  Status deform_and_quantize(double scalar, StageTimes& times);
  Status gpu_deform_and_quantize(double scalar, StageTimes& times);

  const StreamModel* model_ = nullptr;
  std::unique_ptr<deform::Deformer> deformer_;
  vulkan::VulkanDeformer* vulkan_ = nullptr;  // deformer_ itself, when it is the GPU
  std::unique_ptr<pv::BreathingTimeline> timeline_;
  double breath_origin_s_ = 0.0;  // stream time at which timeline_ took over
  double breath_offset_s_ = 0.0;  // timeline_ time at breath_origin_s_
  std::unique_ptr<proto::StreamEncoder> encoder_;
  std::vector<float> positions_;
  std::vector<std::int32_t> quantized_, reference_;
  std::uint64_t reference_seq_ = 0;
  bool has_reference_ = false;
  std::uint64_t started_ticket_ = 0;  // a GPU frame started ahead, 0 for none
  float started_scalar_ = 0.0f;       // the shader scalar it was started with
};

}  // namespace lungstream::server
