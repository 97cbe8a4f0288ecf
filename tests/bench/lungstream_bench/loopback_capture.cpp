#include "loopback_capture.h"

#include <chrono>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace lungstream::bench {
namespace {

using namespace std::chrono_literals;

testing::Process start_tcpdump(std::uint32_t domain, const std::string& pcap_path,
                               unsigned snap_bytes) {
  const unsigned first_port = 7400 + 250 * domain;
  return testing::Process::spawn(
      // --immediate-mode: without it packets wait in the kernel's ring in
      // blocks, and those of the last block are lost when tcpdump stops; a
      // 64 MiB ring (-B) holds bursts of Cyclone's 64 KB datagrams.
      {LUNGSTREAM_TCPDUMP, "-i", "lo", "--immediate-mode", "-B", "65536", "-U", "-s",
       std::to_string(snap_bytes), "-w", pcap_path, "udp", "portrange",
       std::to_string(first_port) + "-" + std::to_string(first_port + 249)},
      pcap_path + ".log");
}

std::uint32_t u32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, sizeof v);  // the pcap is in this machine's byte order
  return v;
}

}  // namespace

LoopbackCapture::LoopbackCapture(std::uint32_t domain, const std::string& pcap_path,
                                 unsigned snap_bytes)
    : pcap_path_(pcap_path), tcpdump_(start_tcpdump(domain, pcap_path, snap_bytes)) {
  for (int i = 0; i < 400; ++i) {  // up to 20 s
    if (testing::read_file(pcap_path + ".log").find("listening on") != std::string::npos) return;
    if (!tcpdump_.running()) break;
    std::this_thread::sleep_for(50ms);
  }
  throw std::runtime_error("tcpdump did not start (root and tcpdump needed): " +
                           testing::read_file(pcap_path + ".log"));
}

double LoopbackCapture::stop() {
  tcpdump_.signal(SIGINT);
  if (tcpdump_.wait(60s) != 0)
    throw std::runtime_error("tcpdump failed: " + testing::read_file(pcap_path_ + ".log"));
  const std::string pcap = testing::read_file(pcap_path_);
  // pcap: a 24-byte file header, then per packet 16 bytes (seconds,
  // microseconds, captured length, original length) and the captured bytes.
  constexpr double kHeaders = 14 + 20 + 8;  // Ethernet, IPv4, UDP
  double payload = 0;
  for (std::size_t at = 24; at + 16 <= pcap.size(); at += 16 + u32(pcap, at + 8))
    payload += u32(pcap, at + 12) - kHeaders;
  return payload;
}

}  // namespace lungstream::bench
