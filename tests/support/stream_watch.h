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
