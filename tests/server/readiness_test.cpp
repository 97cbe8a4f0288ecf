// /readyz's decision: ready only while frames are fresh.
#include "readiness.h"

#include <gtest/gtest.h>

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;

TEST(Readiness, NotReadyBeforeTheFirstFrame) {
  Readiness readiness;
  EXPECT_EQ(readiness.not_ready_reason(Readiness::Clock::now()), "no frame published yet");
}

TEST(Readiness, ReadyWhileTheNewestFrameIsAtMostASecondOld) {
  Readiness readiness;
  const auto published = Readiness::Clock::now();
  readiness.frame_published(published);
  EXPECT_EQ(readiness.not_ready_reason(published), "");
  EXPECT_EQ(readiness.not_ready_reason(published + Readiness::kMaxFrameAge), "");
  EXPECT_EQ(readiness.not_ready_reason(published + 1500ms), "no frame published for 1500 ms");
  readiness.frame_published(published + 1500ms);  // the loop recovered
  EXPECT_EQ(readiness.not_ready_reason(published + 1600ms), "");
}

}  // namespace
}  // namespace lungstream::server
