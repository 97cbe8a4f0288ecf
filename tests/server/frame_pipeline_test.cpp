// FramePipeline on the Vulkan backend (lavapipe in CI) against the same
// pipeline on the CPU: with the next frame submitted ahead, every frame must
// still be the one its time asks for, also when the next frame comes at
// another time (a skipped slot) or the breathing changes between.
#include <gtest/gtest.h>

#include <vector>

#include "frame_pipeline.h"
#include "stream_model.h"

namespace lungstream::server {
namespace {

std::string content_of(const v1::Frame& frame) { return frame.SerializeAsString(); }

deform::DeformerOptions on(deform::Backend backend) {
  deform::DeformerOptions options;
  options.backend = backend;
  options.threads = 1;
  return options;
}

FrameSlot slot_at(std::uint64_t seq, std::uint64_t slot, bool keyframe) {
  return {seq, static_cast<double>(slot) / 60.0,
          1'700'000'000'000'000'000 + static_cast<std::int64_t>(slot) * 16'666'667, keyframe, {}};
}

// Runs the slots 0 to 29 at 60 Hz but 11 and 12 (skipped), the breathing
// changing before slot 20, through `ahead`, started on the next slot after
// each frame, and `fresh`, which submits each frame when it is produced: every
// frame must be the same, and `ahead` must have its frame ready but at slots
// 0, 13 and 20 (nothing started, or started for another time or breathing).
void expect_frames_started_ahead_to_be_their_slots(FramePipeline& ahead, FramePipeline& fresh) {
  auto obstructive = pv::find_preset("obstructive");
  ASSERT_TRUE(obstructive.ok());
  std::vector<std::uint64_t> slots;
  for (std::uint64_t s = 0; s < 30; ++s)
    if (s != 11 && s != 12) slots.push_back(s);
  int started_ahead = 0;
  std::uint64_t seq = 1;
  for (std::uint64_t slot : slots) {
    const double t = static_cast<double>(slot) / 60.0, next = static_cast<double>(slot + 1) / 60.0;
    if (slot == 20) {
      ASSERT_TRUE(fresh.set_patient(*obstructive, t).ok());
      ASSERT_TRUE(ahead.set_patient(*obstructive, t).ok());
    }
    const bool key = slot % 10 == 0;
    auto want = fresh.produce(slot_at(seq, slot, key));
    auto got = ahead.produce(slot_at(seq, slot, key));
    ASSERT_TRUE(want.ok() && got.ok()) << slot;
    ASSERT_TRUE(ahead.start_ahead(next).ok());
    EXPECT_EQ(content_of(got->frame), content_of(want->frame)) << "slot " << slot;
    EXPECT_EQ(got->frame.depicts_time_ns(), slot_at(seq, slot, key).depicts_time_ns);
    EXPECT_EQ(got->frame.server_time_ns(), 0) << "stamped when published, not here";
    if (got->times.prefetched) ++started_ahead;
    if (slot == 0 || slot == 13 || slot == 20) {
      EXPECT_FALSE(got->times.prefetched) << "slot " << slot;
    }
    ++seq;
  }
  EXPECT_EQ(started_ahead, static_cast<int>(slots.size()) - 3);
}

// The built-in 5000-vertex lung, with or without a deformation basis.
Result<StreamModel> lung_stream(bool use_basis) {
  StreamModelOptions options;
  options.mesh = "builtin:5000";
  options.use_basis = use_basis;
  return build_stream_model(options);
}

Result<std::unique_ptr<FramePipeline>> normal_breathing(const StreamModel& model, deform::Backend backend) {
  auto normal = pv::find_preset("normal");
  if (!normal) return normal.error();
  return FramePipeline::create(model, on(backend), "lung", *normal);
}

TEST(FramePipeline, GpuFramesStartedAheadAreTheFramesTheirTimesAskFor) {
  auto model = lung_stream(true);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto cpu = normal_breathing(*model, deform::Backend::cpu);
  ASSERT_TRUE(cpu.ok()) << cpu.error().message;
  auto gpu = normal_breathing(*model, deform::Backend::vulkan);
  if (!gpu.ok()) GTEST_SKIP() << "no Vulkan device: " << gpu.error().message;
  ASSERT_EQ((*gpu)->backend(), "vulkan");
  expect_frames_started_ahead_to_be_their_slots(**gpu, **cpu);
}

// The codec reads the previous frame where the deformer left it; a frame
// submitted afresh (after one started for another time) would overwrite it,
// so it must be kept first, or the predicted frame of slot 13 comes out
// wrong. Without a basis every predicted frame is coded from the previous one.
TEST(FramePipeline, CpuFramesSubmittedAfreshStillPredictFromThePreviousFrame) {
  auto model = lung_stream(false);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto fresh = normal_breathing(*model, deform::Backend::cpu);
  auto ahead = normal_breathing(*model, deform::Backend::cpu);
  ASSERT_TRUE(fresh.ok() && ahead.ok());
  expect_frames_started_ahead_to_be_their_slots(**ahead, **fresh);
}

// The keyframe policy decides; the pipeline refuses to invent a reference.
TEST(FramePipeline, APredictedFrameBeforeAnyFrameIsRefused) {
  StreamModelOptions options;
  options.mesh = "builtin:2000";
  auto model = build_stream_model(options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto normal = pv::find_preset("normal");
  ASSERT_TRUE(normal.ok());
  auto pipeline = FramePipeline::create(*model, on(deform::Backend::cpu), "lung", *normal);
  ASSERT_TRUE(pipeline.ok()) << pipeline.error().message;
  EXPECT_FALSE((*pipeline)->produce(slot_at(1, 0, false)).ok());
  auto key = (*pipeline)->produce(slot_at(1, 0, true));
  ASSERT_TRUE(key.ok()) << key.error().message;
  EXPECT_EQ(key->frame.kind(), v1::FRAME_KIND_KEYFRAME);
  auto predicted = (*pipeline)->produce(slot_at(2, 1, false));
  ASSERT_TRUE(predicted.ok()) << predicted.error().message;
  EXPECT_EQ(predicted->frame.kind(), v1::FRAME_KIND_PREDICTED);
}

}  // namespace
}  // namespace lungstream::server
