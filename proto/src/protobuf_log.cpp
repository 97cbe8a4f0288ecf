// libprotobuf's own log lines, routed through spdlog at debug level.
#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>

#include "lungstream/proto/proto.h"

namespace lungstream::proto {
namespace {

void to_debug(google::protobuf::LogLevel, const char* file, int line, const std::string& message) {
  spdlog::debug("protobuf ({}:{}): {}", file, line, message);
}

}  // namespace

void route_protobuf_log_to_debug() { google::protobuf::SetLogHandler(to_debug); }

}  // namespace lungstream::proto
