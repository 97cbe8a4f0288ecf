// The delay relay without a network: its schedule (HeldPackets) on a clock
// the test sets, and its command line. Needs no root.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "held_packets.h"
#include "process.h"

namespace lungstream::testing {
namespace {

using namespace std::chrono_literals;

TEST(HeldPackets, EachPacketLeavesWithinTheSpreadAndCloseOnesReorder) {
  HeldPackets held(20ms, 5ms, 42);
  const HeldPackets::Clock::time_point start{};
  constexpr std::uint32_t kPackets = 1000;
  for (std::uint32_t id = 0; id < kPackets; ++id) held.hold(id, start + id * 1ms);  // 1 ms apart

  std::vector<std::uint32_t> order;
  std::vector<HeldPackets::Clock::duration> waited;
  for (auto now = start; order.size() < kPackets; now += 100us) {
    held.release_due(now, [&](std::uint32_t id) {
      order.push_back(id);
      waited.push_back(now - (start + id * 1ms));
    });
    ASSERT_LT(now - start, 10s) << "a packet was never released";
  }
  for (const auto w : waited) {
    EXPECT_GE(w, 15ms);
    EXPECT_LE(w, 25ms + 100us);  // the test's clock steps 100 us
  }
  EXPECT_EQ(held.released(), kPackets);
  EXPECT_GT(held.reordered(), kPackets / 4) << "packets 1 ms apart, spread 10 ms: most overtake";
  EXPECT_NEAR(held.mean_delay_ms(), 20.0, 0.5);
  EXPECT_FALSE(held.next_due());
}

TEST(HeldPackets, NoJitterKeepsTheOrderAndEverythingLeavesAtOnceOnStop) {
  HeldPackets held(20ms, 0ms, 1);
  const HeldPackets::Clock::time_point start{};
  for (std::uint32_t id = 0; id < 10; ++id) held.hold(id, start + id * 1ms);
  std::vector<std::uint32_t> order;
  held.release_due(start, [&](std::uint32_t id) { order.push_back(id); });
  EXPECT_TRUE(order.empty()) << "nothing is due before its delay";
  held.release_due(
      start, [&](std::uint32_t id) { order.push_back(id); }, true);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(held.reordered(), 0u);
}

TEST(DelayRelayCommandLine, ASpreadWiderThanTheDelayIsOneLineAndExitTwo) {
  std::filesystem::create_directories(LUNGSTREAM_TEST_OUT);
  const std::string log = std::string(LUNGSTREAM_TEST_OUT) + "/relay-bad-option.log";
  Process relay =
      Process::spawn({LUNGSTREAM_DELAY_RELAY_BIN, "--delay-ms", "10", "--jitter-ms", "30"}, log);
  EXPECT_EQ(relay.wait(10s), 2);
  EXPECT_EQ(read_file(log),
            "lungstream_delay_relay: error: --jitter-ms 30 is more than --delay-ms 10\n");
}

}  // namespace
}  // namespace lungstream::testing
