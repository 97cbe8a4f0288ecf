// FramePipeline on the Vulkan backend (lavapipe in CI) against the same
// pipeline on the CPU: with the next frame's GPU work started ahead, every
// frame must still be the one its time asks for, also when the next frame
// comes at another time (a skipped slot) or the breathing changes between.
#include <gtest/gtest.h>

#include <vector>

#include "frame_pipeline.h"
#include "stream_model.h"

namespace lungstream::server {
namespace {

// Everything but the wall-clock stamp, which differs between the two runs.
std::string content_of(v1::Frame frame) {
  frame.clear_server_time_ns();
  return frame.SerializeAsString();
}

TEST(FramePipeline, GpuFramesStartedAheadAreTheFramesTheirTimesAskFor) {
  StreamModelOptions options;
  options.mesh = "builtin:5000";
  auto model = build_stream_model(options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto normal = pv::find_preset("normal");
  auto obstructive = pv::find_preset("obstructive");
  ASSERT_TRUE(normal.ok() && obstructive.ok());
  auto cpu = FramePipeline::create(*model, {deform::Backend::cpu, "", 1}, "lung", *normal);
  ASSERT_TRUE(cpu.ok()) << cpu.error().message;
  auto gpu = FramePipeline::create(*model, {deform::Backend::vulkan, "", 1}, "lung", *normal);
  if (!gpu.ok()) GTEST_SKIP() << "no Vulkan device: " << gpu.error().message;
  ASSERT_TRUE((*gpu)->gpu_quantizes());

  // Slots at 60 Hz; slot 11 and 12 are skipped, and the breathing changes
  // before slot 20. After each frame the GPU is started on the next slot.
  std::vector<std::uint64_t> slots;
  for (std::uint64_t s = 0; s < 30; ++s)
    if (s != 11 && s != 12) slots.push_back(s);
  int started_ahead = 0;
  std::uint64_t seq = 1;
  for (std::uint64_t slot : slots) {
    const double t = static_cast<double>(slot) / 60.0, next = static_cast<double>(slot + 1) / 60.0;
    if (slot == 20) {
      ASSERT_TRUE((*cpu)->set_patient(*obstructive, t).ok());
      ASSERT_TRUE((*gpu)->set_patient(*obstructive, t).ok());
    }
    const bool key = slot % 10 == 0;
    auto want = (*cpu)->produce(seq, t, key);
    auto got = (*gpu)->produce(seq, t, key);
    ASSERT_TRUE(want.ok() && got.ok()) << slot;
    ASSERT_TRUE((*gpu)->start_ahead(next).ok());
    ASSERT_TRUE((*cpu)->start_ahead(next).ok());  // nothing to start on the CPU
    EXPECT_EQ(content_of(got->frame), content_of(want->frame)) << "slot " << slot;
    if (got->times.prefetched) ++started_ahead;
    if (slot == 0 || slot == 13 || slot == 20) {  // nothing started, or started for another time
      EXPECT_FALSE(got->times.prefetched) << "slot " << slot;
    }
    ++seq;
  }
  EXPECT_EQ(started_ahead, static_cast<int>(slots.size()) - 3);
}

}  // namespace
}  // namespace lungstream::server
