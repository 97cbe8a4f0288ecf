// The small stream every frame fuzz target decodes against, and helpers the
// corpus generator shares with the targets so seeds match what they expect.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "../codec/synthetic.h"
#include "lungstream/proto/stream_codec.h"

namespace lungstream::fuzz {

inline constexpr char kStreamId[] = "fuzz";
// Stream infos that declare more vertices are skipped: a valid StreamInfo
// may make a client allocate up to the codec limits (GiBs), which says
// nothing about the decoder and only trips the fuzzer's memory limit.
inline constexpr std::uint32_t kMaxFuzzVertices = 1u << 16;

struct Fixture {
  codec::test::Surface surface = codec::test::sphere(8, 12);
  codec::Grid grid;
  codec::Basis basis;
  std::vector<std::int32_t> reference;  // the frame predicted frames refer to (seq 1)
  std::vector<std::int32_t> next;       // a frame after it (seq 2)
};

inline std::vector<std::int32_t> quantized(const codec::Grid& grid, const std::vector<float>& p) {
  std::vector<std::int32_t> q(p.size());
  if (!codec::quantize(grid, p, q).ok()) throw std::logic_error("fixture: quantize failed");
  return q;
}

inline const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.grid = *codec::grid_around(x.surface.rest, 0.1);
    const std::span<const float> fields[] = {x.surface.field};
    x.basis = *codec::make_basis(x.grid, x.surface.rest, fields);
    x.reference = quantized(x.grid, codec::test::frame_at(x.surface, 0.4, false, 0.5));
    x.next = quantized(x.grid, codec::test::frame_at(x.surface, 0.4 + 1.0 / 60, false, 0.5));
    return x;
  }();
  return f;
}

inline proto::StreamSetup fixture_setup() {
  const Fixture& f = fixture();
  proto::StreamSetup setup;
  setup.stream_id = kStreamId;
  setup.grid = f.grid;
  setup.vertex_count = f.surface.vertex_count();
  setup.indices = f.surface.indices;
  setup.basis = &f.basis;
  return setup;
}

inline std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace lungstream::fuzz
