// SIGTERM and SIGINT wake the frame sleep at once and leave a flag.
#include "stop_signal.h"

#include <gtest/gtest.h>

#include <csignal>
#include <thread>

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;

TEST(StopSignal, ASignalFromAnotherThreadWakesTheSleep) {
  for (const int number : {SIGTERM, SIGINT}) {
    auto stop = StopSignal::install();
    ASSERT_TRUE(stop) << stop.error().message;
    EXPECT_FALSE(stop->requested());
    std::thread sender([number] {
      std::this_thread::sleep_for(50ms);
      std::raise(number);
    });
    // Returns false (stopped) long before the deadline; true would mean it
    // slept through the signal.
    EXPECT_FALSE(stop->sleep_until(std::chrono::steady_clock::now() + 120s));
    sender.join();
    EXPECT_TRUE(stop->requested());
    EXPECT_EQ(stop->signal_number(), number);
  }
}

TEST(StopSignal, SleepsUntilTheDeadlineWithoutOneAndStopsOnRequest) {
  auto stop = StopSignal::install();
  ASSERT_TRUE(stop);
  EXPECT_FALSE(StopSignal::install());  // once per process at a time
  EXPECT_TRUE(stop->sleep_until(std::chrono::steady_clock::now() + 5ms));
  EXPECT_TRUE(stop->sleep_until(std::chrono::steady_clock::now() - 5ms));
  stop->request();
  EXPECT_FALSE(stop->sleep_until(std::chrono::steady_clock::now() + 120s));
  EXPECT_EQ(stop->signal_number(), 0);
}

}  // namespace
}  // namespace lungstream::server
