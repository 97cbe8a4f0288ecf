#include "join_floor.h"

#include <malloc.h>

#include <chrono>
#include <stdexcept>
#include <vector>

#include "lungstream/huge_pages.h"
#include "memory_floor.h"

namespace lungstream::bench {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What the decoder's buffers cost to write, nothing decoded: value-initialized
// (so written) vectors of its sizes and allocators, freed after each run.
double write_buffers_ms(std::size_t index_count, std::size_t values, std::uint32_t arrays) {
  const auto start = Clock::now();
  std::vector<std::uint32_t> indices(index_count);
  std::vector<HugePageVector<std::int32_t>> basis(arrays);
  for (auto& array : basis) array.resize(values);
  const double ms = ms_since(start);
  // Reads the last values, so the writes before them are not left out.
  volatile std::uint64_t sink = indices.empty() ? 0 : indices.back();
  for (const auto& array : basis) sink = sink + static_cast<std::uint64_t>(array.back());
  return ms;
}

}  // namespace

JoinCost measure_join(const codec::StreamParams& params, std::uint32_t field_count) {
  // A fixed threshold: glibc would otherwise raise it after the first free
  // and serve later runs from memory already touched, a join no client has.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  constexpr int kRuns = 3;
  std::vector<double> decode, floor;
  const std::uint32_t arrays = params.basis.empty() ? 0 : 1 + field_count;
  for (int run = 0; run < kRuns; ++run) {
    const auto start = Clock::now();
    auto decoder = codec::StreamDecoder::create(params);
    decode.push_back(ms_since(start));
    if (!decoder) throw std::runtime_error("join: " + decoder.error().message);
    floor.push_back(write_buffers_ms(std::size_t{params.triangle_count} * 3,
                                     std::size_t{params.vertex_count} * 3, arrays));
  }
  return {median(decode), median(floor)};
}

}  // namespace lungstream::bench
