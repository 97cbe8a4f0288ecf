#include "latency_histogram.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lungstream::server {
namespace {

TEST(LatencyHistogram, EmptyIsAllZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.mean(), 0.0);
  EXPECT_EQ(h.max(), 0.0);
  EXPECT_EQ(h.percentile(0.5), 0.0);
}

TEST(LatencyHistogram, PercentilesWithinOnePercentAndExactMeanAndMax) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(0.01 * i);  // 0.01 .. 10 ms
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.mean(), 5.005, 1e-9);
  EXPECT_DOUBLE_EQ(h.max(), 10.0);
  EXPECT_NEAR(h.percentile(0.5), 5.0, 0.05);
  EXPECT_NEAR(h.percentile(0.99), 9.9, 0.1);
  EXPECT_LE(h.percentile(1.0), 10.0);
}

TEST(LatencyHistogram, OddValuesDoNotBreakIt) {
  LatencyHistogram h;
  h.add(-1.0);
  h.add(std::nan(""));
  h.add(0.0);
  h.add(1e12);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.percentile(0.5), 0.0);
  EXPECT_DOUBLE_EQ(h.max(), 1e12);
  EXPECT_GT(h.percentile(1.0), 1e5);
}

}  // namespace
}  // namespace lungstream::server
