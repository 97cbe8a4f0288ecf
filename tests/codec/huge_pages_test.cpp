// HugePageAllocator (lungstream/huge_pages.h): large buffers come aligned to
// a huge page and behave as any vector; small ones take the ordinary path.
// Whether the kernel grants huge pages is its choice, so it is not asserted.
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

#include "lungstream/huge_pages.h"

namespace lungstream {
namespace {

TEST(HugePageAllocator, LargeBuffersAreAlignedToAHugePageAndHoldTheirValues) {
  const std::size_t n = 3'000'000;  // 12 MB of int32, as a 1M-vertex frame
  HugePageVector<std::int32_t> big(n);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(big.data()) % HugePageAllocator<int>::kHugePage, 0u);
  std::iota(big.begin(), big.end(), -7);
  EXPECT_EQ(big.front(), -7);
  EXPECT_EQ(big.back(), static_cast<std::int32_t>(n) - 8);
  HugePageVector<std::int32_t> copy = big;  // copies and moves keep working
  HugePageVector<std::int32_t> moved = std::move(big);
  EXPECT_EQ(copy, moved);
  moved.resize(n * 2, 5);  // reallocation across the path
  EXPECT_EQ(moved[n * 2 - 1], 5);
  EXPECT_EQ(moved[n - 1], static_cast<std::int32_t>(n) - 8);
}

TEST(HugePageAllocator, SmallBuffersTakeTheOrdinaryPath) {
  HugePageVector<std::uint32_t> small{1, 2, 3};
  small.push_back(4);
  EXPECT_EQ(small.size(), 4u);
  EXPECT_EQ(small[3], 4u);
  HugePageVector<std::uint32_t> empty;
  EXPECT_TRUE(empty.empty());
}

}  // namespace
}  // namespace lungstream
