// What a multi-process test sets up first: every DDS participant of the test
// and of its children on the loopback profile (CYCLONEDDS_URI), a fresh
// output folder named after the running test, and the test's own domain from
// a table, so tests never feed each other.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace lungstream::testing {

struct LoopbackTest {
  std::filesystem::path out;
  std::uint32_t domain = 0;
};

// nullopt (and a test failure naming it) when the running test has no domain in the table.
inline std::optional<LoopbackTest> start_loopback_test(
    const std::string& profile, const std::filesystem::path& out_root,
    const std::map<std::string, std::uint32_t>& domains) {
  setenv("CYCLONEDDS_URI", ("file://" + profile).c_str(), 1);
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto found = domains.find(name);
  if (found == domains.end()) {
    ADD_FAILURE() << "give " << name << " a domain of its own";
    return std::nullopt;
  }
  LoopbackTest t{out_root / name, found->second};
  std::filesystem::remove_all(t.out);
  std::filesystem::create_directories(t.out);
  return t;
}

}  // namespace lungstream::testing
