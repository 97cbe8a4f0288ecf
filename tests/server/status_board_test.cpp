// The status aggregate against hostile ClientStatus values. Labelled
// `untrusted`: CI runs it again under ASan and UBSan.
#include "status_board.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "lungstream/proto/proto.h"
#include "lungstream/v1/control.pb.h"

namespace lungstream::server {
namespace {

void report(StatusBoard& board, const std::string& client, std::uint64_t checksum_failures,
            double delay_ms, StatusBoard::Clock::time_point now) {
  v1::ClientStatus s;
  s.set_stream_id("lung");
  s.set_protocol_version(proto::kProtocolVersion);
  s.set_client_id(client);
  s.set_checksum_failures(checksum_failures);
  s.set_presentation_delay_ms(delay_ms);
  std::vector<std::uint8_t> bytes(s.ByteSizeLong());
  s.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
  board.handle("lung", proto::kProtocolVersion, bytes, now);
}

TEST(StatusBoard, AbsurdClientValuesAreBoundedAndTheSumNeverWraps) {
  StatusBoard board("lung");
  const auto now = StatusBoard::Clock::now();
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  report(board, "honest", 3, 12.5, now);
  report(board, "liar-1", kMax, 1e300, now);
  report(board, "liar-2", kMax, std::numeric_limits<double>::infinity(), now);
  const StatusSummary s = board.summary(now);
  EXPECT_EQ(s.clients_reporting, 3u);
  // Two liars at uint64 max would wrap the sum to 1 below the honest count.
  EXPECT_GE(s.checksum_failures, 3u);
  EXPECT_LE(s.checksum_failures, 3u + 2'000'000'000u);
  EXPECT_LE(s.presentation_delay_ms_max, 3'600'000.0);
  EXPECT_GE(s.presentation_delay_ms_max, 12.5);
}

}  // namespace
}  // namespace lungstream::server
