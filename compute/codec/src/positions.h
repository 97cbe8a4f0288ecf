// A positions section: int32 xyz per vertex through meshoptimizer's vertex
// codec (12-byte vertices), in a section (so zstd follows where it helps).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "section.h"

namespace lungstream::codec::detail {

std::size_t positions_section_bound(std::uint32_t vertex_count);

// q holds 3 * vertex_count values. Returns false when out lacks space.
bool write_positions(ByteWriter& out, std::span<const std::int32_t> q,
                     std::vector<std::uint8_t>& scratch, ZSTD_CCtx* cctx);

// Decodes exactly out.size() / 3 vertices into out (a multiple of 3).
Status read_positions(ByteReader& in, std::span<std::int32_t> out,
                      std::vector<std::uint8_t>& scratch, ZSTD_DCtx* dctx, std::string_view what);

}  // namespace lungstream::codec::detail
