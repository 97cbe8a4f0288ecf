// XXH64 (seed 0) fed in pieces, so a pass that produces or reads a frame's
// values block by block can hash them on the way instead of in a pass of its
// own. Any split of the bytes gives xxh64() of the whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace lungstream::codec::detail {

class Xxh64Stream {
 public:
  Xxh64Stream();
  void update(std::span<const std::uint8_t> bytes);
  void update(std::span<const std::int32_t> values) {
    update({reinterpret_cast<const std::uint8_t*>(values.data()), values.size_bytes()});
  }
  std::uint64_t digest() const;

 private:
  static constexpr std::size_t kStripe = 32;
  std::uint64_t lanes_[4];
  std::uint64_t total_ = 0;
  std::uint8_t pending_[kStripe] = {};  // the bytes of an unfinished stripe
  std::size_t pending_size_ = 0;
};

}  // namespace lungstream::codec::detail
