// A client's join (StreamDecoder::create: topology and basis decoded into
// fresh buffers) next to the floor of writing those buffers, in one run.
#pragma once

#include <cstdint>

#include "lungstream/codec/codec.h"

namespace lungstream::bench {

struct JoinCost {
  double decode_ms = 0.0;  // StreamDecoder::create, median of a few
  double floor_ms = 0.0;   // fresh buffers of the same sizes written once, median of a few
};

// Times StreamDecoder::create(params), and fresh allocations of what it
// allocates (the indices, and the basis's anchor and `field_count` fields
// through the same allocators) written once, first-touch page faults
// included. Throws std::runtime_error if params do not decode.
JoinCost measure_join(const codec::StreamParams& params, std::uint32_t field_count);

}  // namespace lungstream::bench
