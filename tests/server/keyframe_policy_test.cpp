// The keyframe decisions the stream's clients rely on, slot by slot.
#include <gtest/gtest.h>

#include "keyframe_policy.h"

namespace lungstream::server {
namespace {

using Reason = KeyframePolicy::Reason;

TEST(KeyframePolicy, TheFirstFrameThenOneEveryIntervalFromTheLastPublished) {
  KeyframePolicy policy(6);
  EXPECT_EQ(policy.decide(0), Reason::first);
  policy.published(0, Reason::first);
  for (std::uint64_t slot = 1; slot < 6; ++slot) {
    EXPECT_EQ(policy.decide(slot), Reason::none) << slot;
    policy.published(slot, Reason::none);
  }
  EXPECT_EQ(policy.decide(6), Reason::scheduled);
  policy.published(6, Reason::scheduled);
  // Skipped slots bring the next scheduled keyframe earlier in seq, never later.
  EXPECT_EQ(policy.decide(13), Reason::scheduled);
}

TEST(KeyframePolicy, ManyRequestsBetweenTwoFramesGiveOneKeyframe) {
  KeyframePolicy policy(1000);
  policy.published(0, policy.decide(0));
  policy.request();
  policy.request();
  policy.request();
  EXPECT_EQ(policy.decide(1), Reason::requested);
  policy.published(1, Reason::requested);
  EXPECT_EQ(policy.decide(2), Reason::none);
}

TEST(KeyframePolicy, AFrameThatDidNotReachDdsForcesTheNext) {
  KeyframePolicy policy(1000);
  policy.published(0, policy.decide(0));
  EXPECT_EQ(policy.decide(1), Reason::none);
  policy.failed();
  EXPECT_EQ(policy.decide(2), Reason::forced);
  policy.published(2, Reason::forced);
  EXPECT_EQ(policy.decide(3), Reason::none);
  policy.force();  // the breathing changed
  EXPECT_EQ(policy.decide(4), Reason::forced);
  EXPECT_TRUE(outside_schedule(Reason::forced) && outside_schedule(Reason::requested));
  EXPECT_FALSE(outside_schedule(Reason::first) || outside_schedule(Reason::scheduled));
}

TEST(KeyframePolicy, UntilAKeyframeIsPublishedEveryFrameIsTheFirst) {
  KeyframePolicy policy(1000);
  EXPECT_EQ(policy.decide(0), Reason::first);
  policy.failed();
  EXPECT_EQ(policy.decide(1), Reason::first);
}

}  // namespace
}  // namespace lungstream::server
