// The connection state's rules on a made-up clock.
#include "connection.h"

#include <gtest/gtest.h>

namespace lungstream::sdk {
namespace {

using namespace std::chrono_literals;
using Clock = Connection::Clock;

TEST(Connection, WaitsUntilTheFirstFrameThenFollows) {
  Connection c(500ms, 5000ms);
  const Clock::time_point t0{};
  EXPECT_EQ(c.state(), ConnectionState::waiting);
  EXPECT_FALSE(c.tick(t0 + 10s));  // nothing adopted: no timeout applies
  EXPECT_FALSE(c.adopted(1, t0));  // the first stream is still "waiting" for its frame
  const auto e = c.frame_verified(t0 + 10ms);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->previous, ConnectionState::waiting);
  EXPECT_EQ(e->state, ConnectionState::following);
  EXPECT_EQ(e->generation, 1u);
  EXPECT_FALSE(c.frame_verified(t0 + 20ms));  // no change, no event
}

TEST(Connection, GoesStaleWithoutFramesAndFollowsAgainWhenTheyReturn) {
  Connection c(500ms, 5000ms);
  const Clock::time_point t0{};
  (void)c.adopted(1, t0);
  (void)c.frame_verified(t0);
  EXPECT_FALSE(c.tick(t0 + 499ms));
  EXPECT_FALSE(c.may_be_replaced());
  const auto stale = c.tick(t0 + 500ms);
  ASSERT_TRUE(stale);
  EXPECT_EQ(stale->state, ConnectionState::stale);
  // A live server that pauses keeps its stream: only its leaving hands it over.
  EXPECT_FALSE(c.may_be_replaced());
  EXPECT_EQ(c.stale_periods(), 1u);
  const auto back = c.frame_verified(t0 + 600ms);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->previous, ConnectionState::stale);
  EXPECT_EQ(back->state, ConnectionState::following);
}

TEST(Connection, IsLostAfterLostAfterOrWhenTheServerLeaves) {
  Connection quiet(500ms, 2000ms);
  const Clock::time_point t0{};
  (void)quiet.adopted(1, t0);
  (void)quiet.frame_verified(t0);
  (void)quiet.tick(t0 + 600ms);
  const auto lost = quiet.tick(t0 + 2s);
  ASSERT_TRUE(lost);
  EXPECT_EQ(lost->previous, ConnectionState::stale);
  EXPECT_EQ(lost->state, ConnectionState::lost);
  EXPECT_FALSE(quiet.tick(t0 + 10s));  // lost stays lost
  // Lost by time while its writers are still matched: it keeps its stream.
  EXPECT_FALSE(quiet.may_be_replaced());

  Connection gone(500ms, 2000ms);
  (void)gone.adopted(1, t0);
  (void)gone.frame_verified(t0);
  const auto left = gone.server_gone();
  ASSERT_TRUE(left);
  EXPECT_EQ(left->state, ConnectionState::lost);
  EXPECT_TRUE(gone.may_be_replaced());
  (void)gone.frame_verified(t0 + 1s);  // it came back
  EXPECT_FALSE(gone.may_be_replaced());
}

TEST(Connection, ANewServerRunIsRestartedUntilItsFirstFrame) {
  Connection c(500ms, 5000ms);
  const Clock::time_point t0{};
  (void)c.adopted(1, t0);
  (void)c.frame_verified(t0);
  (void)c.server_gone();
  const auto restarted = c.adopted(2, t0 + 1s);
  ASSERT_TRUE(restarted);
  EXPECT_EQ(restarted->previous, ConnectionState::lost);
  EXPECT_EQ(restarted->state, ConnectionState::restarted);
  EXPECT_EQ(restarted->generation, 2u);
  // Not stale while its first frame is due, only lost after lost_after.
  EXPECT_FALSE(c.tick(t0 + 1s + 600ms));
  const auto following = c.frame_verified(t0 + 1s + 700ms);
  ASSERT_TRUE(following);
  EXPECT_EQ(following->state, ConnectionState::following);
  EXPECT_EQ(following->generation, 2u);
}

TEST(Connection, AStreamWithoutFramesYetIsNotReplacedWhileItsServerIsThere) {
  Connection c(500ms, 5000ms);
  const Clock::time_point t0{};
  (void)c.adopted(1, t0);
  (void)c.tick(t0 + 10s);
  EXPECT_FALSE(c.may_be_replaced());
  (void)c.server_gone();
  EXPECT_TRUE(c.may_be_replaced());
}

TEST(Connection, AContestedStreamIsAnEventOfItsOwnAndMarksTheStateEvents) {
  Connection c(500ms, 5000ms);
  const Clock::time_point t0{};
  (void)c.adopted(1, t0);
  (void)c.frame_verified(t0);
  const auto contested = c.set_contested(true);
  ASSERT_TRUE(contested);
  EXPECT_TRUE(contested->contested);
  EXPECT_EQ(contested->state, ConnectionState::following);
  EXPECT_EQ(contested->previous, ConnectionState::following);
  EXPECT_FALSE(c.set_contested(true));  // no change, no event
  const auto stale = c.tick(t0 + 500ms);
  ASSERT_TRUE(stale);
  EXPECT_TRUE(stale->contested);
  const auto clear = c.set_contested(false);
  ASSERT_TRUE(clear);
  EXPECT_FALSE(clear->contested);
  EXPECT_FALSE(c.contested());
}

}  // namespace
}  // namespace lungstream::sdk
