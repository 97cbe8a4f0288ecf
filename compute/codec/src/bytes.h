// Little-endian byte writer and bounds-checked reader for the codec formats.
// The reader never reads past its span: every read reports failure instead.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace lungstream::codec::detail {

class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::uint8_t> out) : out_(out) {}

  // Each put returns false (and writes nothing) when the output is full.
  bool put_u8(std::uint8_t v) { return put_bytes(std::span<const std::uint8_t>(&v, 1)); }
  bool put_u32(std::uint32_t v) {
    std::uint8_t b[4];
    for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    return put_bytes(b);
  }
  bool put_i32(std::int32_t v) { return put_u32(static_cast<std::uint32_t>(v)); }
  bool put_bytes(std::span<const std::uint8_t> bytes) {
    if (bytes.size() > out_.size() - size_) return false;
    if (!bytes.empty()) std::memcpy(out_.data() + size_, bytes.data(), bytes.size());
    size_ += bytes.size();
    return true;
  }
  // The unwritten rest of the output, for encoders that write in place.
  std::span<std::uint8_t> rest() { return out_.subspan(size_); }
  void advance(std::size_t n) { size_ += n; }
  std::size_t size() const { return size_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t size_ = 0;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in) : in_(in) {}

  bool get_u8(std::uint8_t& v) {
    if (remaining() < 1) return false;
    v = in_[pos_++];
    return true;
  }
  bool get_u32(std::uint32_t& v) {
    if (remaining() < 4) return false;
    v = 0;
    for (int i = 0; i < 4; ++i)
      v |= std::uint32_t{in_[pos_ + static_cast<std::size_t>(i)]} << (8 * i);
    pos_ += 4;
    return true;
  }
  bool get_i32(std::int32_t& v) {
    std::uint32_t u = 0;
    if (!get_u32(u)) return false;
    v = static_cast<std::int32_t>(u);
    return true;
  }
  bool get_bytes(std::size_t n, std::span<const std::uint8_t>& bytes) {
    if (remaining() < n) return false;
    bytes = in_.subspan(pos_, n);
    pos_ += n;
    return true;
  }
  std::size_t remaining() const { return in_.size() - pos_; }
  std::size_t position() const { return pos_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

}  // namespace lungstream::codec::detail
