// What a StreamInfo says, in the SDK's own types (protobuf stays in here).
#pragma once

#include <string>

#include "lungstream/sdk/stream.h"
#include "lungstream/v1/stream.pb.h"

namespace lungstream::sdk {

StreamSummary summarize(const v1::StreamInfo& info, std::string server_id);

}  // namespace lungstream::sdk
