// The frame clock on a fake clock: time points are made up, nothing sleeps.
#include "scheduler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace lungstream::server {
namespace {

using namespace std::chrono;
using TimePoint = FrameScheduler::TimePoint;
const TimePoint kStart = TimePoint{} + hours(1000);

nanoseconds exact_offset(std::uint64_t k, double rate) {
  return nanoseconds(std::llround(static_cast<double>(k) * 1e9 / rate));
}

TEST(FrameScheduler, NoDriftOverAHundredThousandFrames) {
  for (const double rate : {60.0, 59.94, 90.0, 7.0}) {
    FrameScheduler s(kStart, rate);
    const nanoseconds period = exact_offset(1, rate);
    for (std::uint64_t k = 0; k < 100'000; ++k) {
      ASSERT_EQ(s.slot(), k);
      ASSERT_EQ(s.due() - kStart, exact_offset(k, rate)) << "rate " << rate << " frame " << k;
      // Each frame takes 40% of a period, and a little rounding noise.
      EXPECT_EQ(s.advance(s.due() + period * 2 / 5 + nanoseconds(k % 7)), 0u);
    }
    EXPECT_EQ(s.skipped(), 0u);
    // 100000 frames later the schedule is where k / rate says, to the nanosecond.
    EXPECT_EQ(s.due() - kStart, exact_offset(100'000, rate));
    EXPECT_DOUBLE_EQ(s.time_s(100'000), 100'000 / rate);
  }
}

TEST(FrameScheduler, LateFramesSkipThePassedSlotsAndCountThem) {
  FrameScheduler s(kStart, 100.0);  // 10 ms slots
  // Frame 0 finishes 25 ms after it was due: slots 1 and 2 have passed.
  EXPECT_EQ(s.advance(kStart + milliseconds(25)), 2u);
  EXPECT_EQ(s.slot(), 3u);
  EXPECT_EQ(s.due(), kStart + milliseconds(30));
  EXPECT_EQ(s.skipped(), 2u);
  // On time again: no more skips.
  EXPECT_EQ(s.advance(kStart + milliseconds(31)), 0u);
  EXPECT_EQ(s.slot(), 4u);
  EXPECT_EQ(s.skipped(), 2u);
}

TEST(FrameScheduler, FinishingExactlyAtTheNextSlotSkipsNothing) {
  FrameScheduler s(kStart, 100.0);
  EXPECT_EQ(s.advance(kStart + milliseconds(10)), 0u);
  EXPECT_EQ(s.slot(), 1u);
  EXPECT_EQ(s.advance(kStart + milliseconds(20) + nanoseconds(1)), 1u);
  EXPECT_EQ(s.slot(), 3u);
}

TEST(FrameScheduler, AStallIsNotFollowedByABurst) {
  FrameScheduler s(kStart, 60.0);
  // One frame stalls for ten seconds.
  const TimePoint after_stall = kStart + seconds(10) + microseconds(1);
  const std::uint64_t skipped = s.advance(after_stall);
  EXPECT_EQ(skipped, 600u);  // slots 1..600 passed (600 was due at exactly 10 s)
  // The next slot is in the future: the caller sleeps, it does not catch up.
  EXPECT_GT(s.due(), after_stall);
  EXPECT_LE(s.due() - after_stall, exact_offset(1, 60.0));
  // And the frames after it follow the cadence, one slot each.
  for (int i = 0; i < 100; ++i) EXPECT_EQ(s.advance(s.due() + milliseconds(1)), 0u);
  EXPECT_EQ(s.skipped(), 600u);
}

TEST(FrameScheduler, VeryLongStallsCostNoTimeAndStayExact) {
  FrameScheduler s(kStart, 60.0);
  const TimePoint now = kStart + hours(24 * 30);
  s.advance(now);
  EXPECT_GE(s.due(), now);
  EXPECT_LT(s.due() - now, exact_offset(1, 60.0) + nanoseconds(1));
  EXPECT_EQ(s.due() - kStart, exact_offset(s.slot(), 60.0));
  EXPECT_EQ(s.skipped(), s.slot() - 1);
}

TEST(FrameScheduler, RefusesAnUnusableRate) {
  EXPECT_THROW(FrameScheduler(kStart, 0.0), std::invalid_argument);
  EXPECT_THROW(FrameScheduler(kStart, -5.0), std::invalid_argument);
  EXPECT_THROW(FrameScheduler(kStart, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace lungstream::server
