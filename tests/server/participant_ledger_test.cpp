// The ledger that tells refused participants from those that took part,
// on a clock the test moves.
#include "participant_ledger.h"

#include <gtest/gtest.h>

#include <string>

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;
using Clock = ParticipantLedger::Clock;

class Ledger : public ::testing::Test {
 protected:
  ParticipantLedger ledger{10s, 4};
  Clock::time_point t0 = Clock::now();
};

TEST_F(Ledger, AParticipantThatShowsAnEndpointIsAuthenticated) {
  ledger.discovered("headset", t0);
  ledger.endpoint_seen("headset", t0 + 100ms);
  EXPECT_TRUE(ledger.expire(t0 + 60s).empty());
  EXPECT_FALSE(ledger.left("headset"));
  EXPECT_EQ(ledger.counts().discovered, 1u);
  EXPECT_EQ(ledger.counts().authenticated, 1u);
  EXPECT_EQ(ledger.counts().refused, 0u);
}

TEST_F(Ledger, AnEndpointBeforeItsParticipantCountsOnce) {
  ledger.endpoint_seen("headset", t0);
  ledger.endpoint_seen("headset", t0);
  ledger.discovered("headset", t0);
  EXPECT_EQ(ledger.counts().discovered, 1u);
  EXPECT_EQ(ledger.counts().authenticated, 1u);
}

TEST_F(Ledger, NoEndpointWithinTheGracePeriodIsRefusedOnce) {
  ledger.discovered("intruder", t0);
  EXPECT_TRUE(ledger.expire(t0 + 9s).empty());
  EXPECT_EQ(ledger.expire(t0 + 10s), std::vector<std::string>{"intruder"});
  EXPECT_TRUE(ledger.expire(t0 + 20s).empty());
  EXPECT_FALSE(ledger.left("intruder"));  // already counted
  EXPECT_EQ(ledger.counts().refused, 1u);
}

TEST_F(Ledger, LeavingWithoutAnEndpointIsRefused) {
  ledger.discovered("intruder", t0);
  EXPECT_TRUE(ledger.left("intruder"));
  EXPECT_FALSE(ledger.left("intruder"));
  EXPECT_FALSE(ledger.left("never-seen"));
  EXPECT_EQ(ledger.counts().refused, 1u);
}

TEST_F(Ledger, ASlowHandshakeMovesARefusalToAuthenticated) {
  ledger.discovered("slow", t0);
  ASSERT_EQ(ledger.expire(t0 + 11s).size(), 1u);
  ledger.endpoint_seen("slow", t0 + 12s);
  EXPECT_EQ(ledger.counts().refused, 0u);
  EXPECT_EQ(ledger.counts().authenticated, 1u);
}

TEST_F(Ledger, AFloodOfNewParticipantsIsBoundedAndCountedAsRefused) {
  ledger.discovered("headset", t0);
  ledger.endpoint_seen("headset", t0 + 1s);
  for (int i = 0; i < 100; ++i) ledger.discovered("fake-" + std::to_string(i), t0);
  EXPECT_EQ(ledger.counts().discovered, 101u);
  EXPECT_EQ(ledger.counts().evicted, 97u);  // capacity 4
  // The headset, seen last, stays; each evicted fake never authenticated.
  EXPECT_EQ(ledger.counts().refused, 97u);
  EXPECT_FALSE(ledger.left("headset"));
  EXPECT_EQ(ledger.expire(t0 + 10s).size(), 3u);
  EXPECT_EQ(ledger.counts().refused, 100u);
}

}  // namespace
}  // namespace lungstream::server
