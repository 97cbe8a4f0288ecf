// An in-process SDK client that waits for the first verified frame of a
// stream: how the multi-process tests and benchmarks know a server is up.
#pragma once

#include <chrono>
#include <memory>

#include "lungstream/sdk/client.h"

namespace lungstream::testing {

// The client, once it holds a frame or `limit` has passed (then latest() is
// null). Errors: those of sdk::Client::create.
sdk::Result<std::unique_ptr<sdk::Client>> watch_stream(const sdk::ClientOptions& options,
                                                        std::chrono::seconds limit);

}  // namespace lungstream::testing

namespace lungstream::testing {

// Blocks until `client` has verified a frame of seq >= seq (of any
// generation), or `limit` passed. Uses the client's frame callback while it
// waits. Returns whether it got there.
bool wait_for_seq(sdk::Client& client, std::uint64_t seq, std::chrono::seconds limit);

// Blocks until `client`'s connection state is `state`, or `limit` passed.
// Uses the client's state callback while it waits.
bool wait_for_state(sdk::Client& client, sdk::ConnectionState state, std::chrono::seconds limit);

}  // namespace lungstream::testing
