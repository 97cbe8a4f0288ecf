// The clock filter on a simulated network: a client clock off the server's
// by an offset and a 50 ppm drift, exchanges with jittery, asymmetric
// delays, and a client clock that jumps.
#include "clock_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace lungstream::sdk {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kEpoch = 1'765'000'000'000'000'000;  // true time starts here (ns)

// True time t; the server's clock reads t, the client's runs 50 ppm slower
// and `offset` behind at the start (plus any jump since).
class SimulatedPair {
 public:
  explicit SimulatedPair(std::int64_t offset) : offset_(offset) {}

  std::int64_t client(std::int64_t t) const {
    return kEpoch + static_cast<std::int64_t>(static_cast<double>(t - kEpoch) / (1 + 50e-6)) -
           offset_ + jump_;
  }
  // The server minus client offset at client instant c.
  std::int64_t true_offset_at_client(std::int64_t c) const {
    const double since = static_cast<double>(c - jump_ + offset_ - kEpoch) * (1 + 50e-6);
    return kEpoch + static_cast<std::int64_t>(since) - c;
  }
  void jump(std::int64_t by) { jump_ += by; }

  // One exchange starting at true time t: the request queues more (mean
  // 2 ms) than the reply (mean 0.5 ms), both at least a few hundred us.
  TimeExchange exchange(std::int64_t t) {
    const std::int64_t out = 300'000 + static_cast<std::int64_t>(forward_(rng_));
    const std::int64_t back = 200'000 + static_cast<std::int64_t>(backward_(rng_));
    TimeExchange x;
    x.t1 = client(t);
    x.t2 = t + out;
    x.t3 = t + out + 50'000;
    x.t4 = client(t + out + 50'000 + back);
    return x;
  }

 private:
  std::int64_t offset_;
  std::int64_t jump_ = 0;
  std::mt19937_64 rng_{14};
  std::exponential_distribution<double> forward_{1.0 / 2e6}, backward_{1.0 / 5e5};
};

// Feeds n exchanges a `period` apart from true time *t; returns the jumps seen.
int feed(ClockFilter& filter, SimulatedPair& pair, std::int64_t* t, int n, std::int64_t period) {
  int jumps = 0;
  for (int i = 0; i < n; ++i, *t += period) jumps += filter.add(pair.exchange(*t)) ? 1 : 0;
  return jumps;
}

std::int64_t error_at_reference(const ClockFilter& filter, const SimulatedPair& pair) {
  const FilterEstimate& e = filter.estimate();
  return e.offset_ns - pair.true_offset_at_client(e.reference_client_ns);
}

TEST(ClockFilter, ConvergesWithinHalfAMillisecondDespiteAsymmetricJitterAndDrift) {
  SimulatedPair pair(-120 * kMs);
  ClockFilter filter;
  std::int64_t t = kEpoch;
  EXPECT_EQ(feed(filter, pair, &t, 10, 100 * kMs), 0);  // the fast start
  ASSERT_TRUE(filter.estimate().valid);
  EXPECT_LT(std::abs(error_at_reference(filter, pair)), kMs / 2);
  EXPECT_EQ(feed(filter, pair, &t, 60, 1000 * kMs), 0);
  const FilterEstimate& e = filter.estimate();
  ASSERT_TRUE(e.valid);
  EXPECT_LT(std::abs(error_at_reference(filter, pair)), kMs / 2);
  EXPECT_LE(std::abs(error_at_reference(filter, pair)), e.uncertainty_ns);
  EXPECT_NEAR(e.drift_ppm, 50.0, 20.0);
  // The drift carries the estimate a second past the newest exchange.
  const std::int64_t later = e.reference_client_ns + 1000 * kMs;
  const double predicted = static_cast<double>(e.offset_ns) + e.drift_ppm * 1e-6 * 1e9;
  EXPECT_LT(std::abs(predicted - static_cast<double>(pair.true_offset_at_client(later))),
            0.5 * kMs);
  EXPECT_GT(e.round_trip_ns, 0);
  EXPECT_EQ(filter.jumps(), 0u);
}

TEST(ClockFilter, AJumpOfTheClientsClockIsDetectedAndReestimated) {
  SimulatedPair pair(37 * kMs);
  ClockFilter filter;
  std::int64_t t = kEpoch;
  feed(filter, pair, &t, 30, 1000 * kMs);
  ASSERT_TRUE(filter.estimate().valid);
  pair.jump(500 * kMs);
  EXPECT_EQ(feed(filter, pair, &t, ClockFilter::kJumpExchanges - 1, 1000 * kMs), 0);
  EXPECT_EQ(feed(filter, pair, &t, 1, 1000 * kMs), 1);
  EXPECT_EQ(filter.jumps(), 1u);
  EXPECT_FALSE(filter.estimate().valid);  // the window holds only the jump's exchanges
  feed(filter, pair, &t, 10, 1000 * kMs);
  ASSERT_TRUE(filter.estimate().valid);
  EXPECT_LT(std::abs(error_at_reference(filter, pair)), kMs / 2);
  EXPECT_EQ(filter.jumps(), 1u);
}

TEST(ClockFilter, ASingleFarOffExchangeIsNotAJump) {
  SimulatedPair pair(0);
  ClockFilter filter;
  std::int64_t t = kEpoch;
  feed(filter, pair, &t, 20, 1000 * kMs);
  const std::int64_t before = filter.estimate().offset_ns;
  // A reply that claims the server's clock 300 ms ahead, once.
  TimeExchange odd = pair.exchange(t);
  odd.t2 += 300 * kMs;
  odd.t3 += 300 * kMs;
  EXPECT_FALSE(filter.add(odd));
  t += 1000 * kMs;
  feed(filter, pair, &t, 5, 1000 * kMs);
  EXPECT_EQ(filter.jumps(), 0u);
  EXPECT_LT(std::abs(filter.estimate().offset_ns - before), kMs);
  EXPECT_LT(std::abs(error_at_reference(filter, pair)), kMs / 2);
}

}  // namespace
}  // namespace lungstream::sdk
