// Bytes on the wire of one DDS domain on the loopback interface: tcpdump
// captures the headers of every UDP datagram on the domain's ports (Cyclone's
// 250 ports from 7400 + 250 * domain), and the capture's datagram sizes are
// summed. Needs root and tcpdump (deploy/install-deps.sh). The security tests
// keep whole packets (snap_bytes 0) to search them for known bytes.
#pragma once

#include <cstdint>
#include <string>

#include "process.h"

namespace lungstream::bench {

class LoopbackCapture {
 public:
  // Starts tcpdump, keeping the first snap_bytes of each packet (0: all of
  // it; 64 hold the lengths and keep the file small), and waits until it listens. Throws
  // std::runtime_error when it does not start.
  LoopbackCapture(std::uint32_t domain, const std::string& pcap_path, unsigned snap_bytes = 64);
  // Stops the capture and returns the UDP payload bytes it saw.
  double stop();

 private:
  std::string pcap_path_;
  testing::Process tcpdump_;
};

}  // namespace lungstream::bench
