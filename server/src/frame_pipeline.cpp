#include "frame_pipeline.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "lungstream/vulkan/vulkan.h"

namespace lungstream::server {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Every volume of one breath must map to a scalar of the model; sampling 512
// points of the breath finds the extremes to well within the model's margin.
Status check_reachable(const deform::DeformationModel& model,
                       const pv::BreathingTimeline& timeline) {
  const pv::Patient& p = timeline.patient();
  const double period = p.pattern.period_s();
  for (int i = 0; i <= 512; ++i) {
    const pv::BreathingSample sample = timeline.sample(period * i / 512.0);
    if (auto s = model.scalar_for_breath(sample.volume_ml, p.pv.frc_ml); !s)
      return invalid_argument("the breathing (FRC " + std::to_string(p.pv.frc_ml) + " ml, TV " +
                              std::to_string(p.pv.tidal_ml) +
                              " ml) is beyond this mesh's model: " + s.error().message);
  }
  return Ok{};
}

v1::BreathingPhase wire_phase(pv::Phase phase) {
  return phase == pv::Phase::inhale ? v1::BREATHING_PHASE_INHALATION
                                    : v1::BREATHING_PHASE_EXHALATION;
}

}  // namespace

FramePipeline::~FramePipeline() = default;

Result<std::unique_ptr<FramePipeline>> FramePipeline::create(const StreamModel& model,
                                                             deform::DeformerOptions deformer,
                                                             std::string stream_id,
                                                             const pv::Patient& patient) {
  std::unique_ptr<FramePipeline> p(new FramePipeline());
  p->model_ = &model;
  if (auto status = p->set_patient(patient, 0.0); !status) return status.error();

  // The deformer quantizes on the stream's own grid, so its integers are the codec's.
  deformer.grid = model.grid;
  auto made = vulkan::make_deformer(model.model, deformer);
  if (!made) return made.error();
  p->deformer_ = std::move(made).value();
  spdlog::info("deformer: {} ({} thread(s)); quantization on the {}", p->deformer_->backend(),
               p->deformer_->threads(), p->deformer_->backend() == "vulkan" ? "GPU" : "CPU");

  p->kept_reference_.resize(model.model->base.size());
  p->encoder_ = std::make_unique<proto::StreamEncoder>(std::move(stream_id), model.vertex_count(),
                                                       model.basis.get());
  return p;
}

std::string_view FramePipeline::backend() const { return deformer_->backend(); }

Status FramePipeline::set_patient(const pv::Patient& patient, double now_s) {
  auto timeline = pv::BreathingTimeline::create(patient);
  if (!timeline) return timeline.error();
  if (auto status = check_reachable(*model_->model, *timeline); !status) return status;
  if (timeline_) {
    const double old_period = timeline_->patient().pattern.period_s();
    const double old_t = now_s - breath_origin_s_ + breath_offset_s_;
    const double fraction = std::fmod(old_t, old_period) / old_period;
    breath_offset_s_ = fraction * patient.pattern.period_s();
  }
  breath_origin_s_ = now_s;
  timeline_ = std::make_unique<pv::BreathingTimeline>(std::move(timeline).value());
  return Ok{};
}

Status FramePipeline::check_patient(const pv::Patient& patient) const {
  auto timeline = pv::BreathingTimeline::create(patient);
  if (!timeline) return timeline.error();
  return check_reachable(*model_->model, *timeline);
}

pv::BreathingSample FramePipeline::sample_at(double time_s) const {
  return timeline_->sample(time_s - breath_origin_s_ + breath_offset_s_);
}

Result<double> FramePipeline::scalar_for(const pv::BreathingSample& sample) const {
  return model_->model->scalar_for_breath(sample.volume_ml, timeline_->patient().pv.frc_ml);
}

Status FramePipeline::start_ahead(double time_s) { return start_ahead(sample_at(time_s)); }

Status FramePipeline::start_ahead(const pv::BreathingSample& breath) {
  ahead_.reset();
  Result<double> scalar = scalar_for(breath);
  if (!scalar) return scalar.error();
  auto submitted = submit(*scalar, nullptr);
  if (!submitted) return submitted.error();
  ahead_ = *submitted;
  return Ok{};
}

Result<FramePipeline::Submitted> FramePipeline::submit(double scalar, StageTimes* times) {
  const std::uint64_t index = submits_;
  if (reference_in_deformer_ && index >= reference_index_ + 2) {
    const auto t0 = Clock::now();
    std::copy(reference_.begin(), reference_.end(), kept_reference_.begin());
    reference_ = kept_reference_;
    reference_in_deformer_ = false;
    if (times != nullptr) times->quantize_ms = ms_since(t0);
  }
  auto ticket = deformer_->submit(scalar);
  if (!ticket) return ticket.error();
  ++submits_;
  return Submitted{*ticket, scalar, index};
}

Result<FramePipeline::Deformed> FramePipeline::deform_and_quantize(double scalar,
                                                                   StageTimes& times) {
  const auto t0 = Clock::now();
  Submitted submitted;
  // The deformation depends on the scalar alone, so an equal one is this frame.
  if (ahead_ && ahead_->scalar == scalar) {
    submitted = *ahead_;
    times.prefetched = true;
  } else {
    auto fresh = submit(scalar, &times);
    if (!fresh) return fresh.error();
    submitted = *fresh;
  }
  ahead_.reset();
  auto frame = deformer_->wait(submitted.ticket);
  if (!frame) return frame.error();
  times.deform_ms = ms_since(t0) - times.quantize_ms;
  return Deformed{frame->quantized, submitted.index};
}

Result<ProducedFrame> FramePipeline::produce(const FrameSlot& slot) {
  if (!slot.keyframe && !has_reference_)
    return invalid_argument("frame " + std::to_string(slot.seq) +
                            ": a predicted frame needs an earlier frame");
  ProducedFrame out;
  const pv::BreathingSample sample = slot.breath ? *slot.breath : sample_at(slot.time_s);
  Result<double> scalar = scalar_for(sample);
  if (!scalar) return scalar.error();
  auto deformed = deform_and_quantize(*scalar, out.times);
  if (!deformed) return deformed.error();

  const auto t0 = Clock::now();
  Result<v1::Frame> frame =
      slot.keyframe ? encoder_->encode(slot.seq, deformed->quantized)
                    : encoder_->encode(slot.seq, deformed->quantized, reference_, reference_seq_);
  out.times.encode_ms = ms_since(t0);
  if (!frame) return frame.error();
  out.frame = std::move(frame).value();
  out.frame.set_depicts_time_ns(slot.depicts_time_ns);
  out.frame.set_phase(wire_phase(sample.phase));
  out.frame.set_phase_fraction(sample.phase_fraction);
  out.frame.set_volume_ml(sample.volume_ml);
  out.frame.set_pressure_cmh2o(sample.pressure_cmh2o);

  // The next frame is predicted from this one, read where the deformer left
  // it until a submit would expire it (submit() keeps a copy then).
  reference_ = deformed->quantized;
  reference_index_ = deformed->index;
  reference_in_deformer_ = true;
  reference_seq_ = slot.seq;
  has_reference_ = true;
  return out;
}

}  // namespace lungstream::server
