// lungstream_delay_relay: delay and reorder for the tests/net router, whose
// kernel has no netem qdisc. The router sends what it forwards to an
// NFQUEUE (iptables -A FORWARD -j NFQUEUE --queue-num Q); this program holds
// each packet there for a uniformly random delay (HeldPackets) and then
// accepts it. Packets are only held, never copied or changed.
// netinet before linux/netfilter.h: glibc then keeps the kernel from redefining in_addr.
#include <arpa/inet.h>
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "held_packets.h"
#include "lungstream/program/program.h"

namespace {

using lungstream::testing::HeldPackets;

volatile std::sig_atomic_t stop_requested = 0;
void request_stop(int) { stop_requested = 1; }

struct HandleCloser {
  void operator()(nfq_handle* h) const { nfq_close(h); }
};
struct QueueCloser {
  void operator()(nfq_q_handle* q) const { nfq_destroy_queue(q); }
};

struct Relay {
  HeldPackets held;
  nfq_q_handle* queue = nullptr;
  std::uint64_t verdict_failures = 0, receive_overruns = 0;

  void accept(std::uint32_t id) {
    if (nfq_set_verdict(queue, id, NF_ACCEPT, 0, nullptr) < 0) ++verdict_failures;
  }
};

int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* packet, void* relay) {
  const nfqnl_msg_packet_hdr* header = nfq_get_msg_packet_hdr(packet);
  if (header != nullptr)
    static_cast<Relay*>(relay)->held.hold(ntohl(header->packet_id), HeldPackets::Clock::now());
  return 0;
}

// The kernel's count of packets it dropped because the queue was full:
// queue_dropped in /proc/net/netfilter/nfnetlink_queue (this namespace's).
std::uint64_t kernel_drops(unsigned queue_number) {
  std::ifstream in("/proc/net/netfilter/nfnetlink_queue");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    unsigned number = 0;
    std::uint64_t portid = 0, total = 0, mode = 0, range = 0, dropped = 0;
    if (fields >> number >> portid >> total >> mode >> range >> dropped && number == queue_number)
      return dropped;
  }
  return 0;
}

// Waits for the next packet or the next release, whichever comes first.
// SIGTERM and SIGINT are blocked except inside ppoll, so a stop is never
// missed between the check and the wait.
void wait_for_work(int fd, const HeldPackets& held) {
  pollfd p{fd, POLLIN, 0};
  timespec timeout{};
  const timespec* wait = nullptr;
  if (const auto due = held.next_due()) {
    const auto left = std::max(*due - HeldPackets::Clock::now(), HeldPackets::Clock::duration{0});
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    timeout = {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    wait = &timeout;
  }
  sigset_t unblocked;
  sigemptyset(&unblocked);
  ppoll(&p, 1, wait, &unblocked);
}

int run(unsigned queue_number, double delay_ms, double jitter_ms, std::uint64_t seed) {
  const auto us = [](double ms) { return std::chrono::microseconds(static_cast<long>(ms * 1000)); };
  Relay relay{HeldPackets(us(delay_ms), us(jitter_ms), seed)};
  const std::unique_ptr<nfq_handle, HandleCloser> handle(nfq_open());
  if (!handle) {
    spdlog::error("cannot open netfilter queues: {}", std::strerror(errno));
    return lungstream::program::kExitFailure;
  }
  const std::unique_ptr<nfq_q_handle, QueueCloser> queue(
      nfq_create_queue(handle.get(), static_cast<std::uint16_t>(queue_number), &on_packet, &relay));
  if (!queue || nfq_set_mode(queue.get(), NFQNL_COPY_META, 0) < 0) {
    spdlog::error("cannot bind queue {} (taken, or not root): {}", queue_number,
                  std::strerror(errno));
    return lungstream::program::kExitFailure;
  }
  relay.queue = queue.get();
  // Room for a burst of 64 KB datagrams, each split into IP fragments.
  nfq_set_queue_maxlen(queue.get(), 16384);
  nfnl_rcvbufsiz(nfq_nfnlh(handle.get()), 16u << 20);
  const int fd = nfq_fd(handle.get());

  sigset_t stops;
  sigemptyset(&stops);
  sigaddset(&stops, SIGTERM);
  sigaddset(&stops, SIGINT);
  sigprocmask(SIG_BLOCK, &stops, nullptr);
  struct sigaction on_stop {};
  on_stop.sa_handler = &request_stop;
  sigaction(SIGTERM, &on_stop, nullptr);
  sigaction(SIGINT, &on_stop, nullptr);
  std::printf("lungstream_delay_relay: ready on queue %u, holding each packet %.1f +- %.1f ms\n",
              queue_number, delay_ms, jitter_ms);
  std::fflush(stdout);

  alignas(8) char buffer[1 << 16];
  const auto accept = [&relay](std::uint32_t id) { relay.accept(id); };
  while (stop_requested == 0) {
    wait_for_work(fd, relay.held);
    for (;;) {
      const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n < 0 && errno == ENOBUFS) ++relay.receive_overruns;  // the kernel dropped messages
      if (n <= 0) break;
      nfq_handle_packet(handle.get(), buffer, static_cast<int>(n));
    }
    relay.held.release_due(HeldPackets::Clock::now(), accept);
  }
  // What is still held leaves now: stopping the relay loses no packet.
  relay.held.release_due(HeldPackets::Clock::now(), accept, true);
  std::printf(
      "lungstream_delay_relay: %llu packets held (mean %.2f ms), %llu reordered, %llu dropped "
      "by the full kernel queue, %llu receive overruns, %llu failed verdicts\n",
      static_cast<unsigned long long>(relay.held.released()), relay.held.mean_delay_ms(),
      static_cast<unsigned long long>(relay.held.reordered()),
      static_cast<unsigned long long>(kernel_drops(queue_number)),
      static_cast<unsigned long long>(relay.receive_overruns),
      static_cast<unsigned long long>(relay.verdict_failures));
  return relay.verdict_failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned queue = 0;
  double delay_ms = 20, jitter_ms = 5;
  std::uint64_t seed = 1;
  return lungstream::program::run_program(
      "lungstream_delay_relay",
      "Holds every packet of netfilter queue Q for a uniformly random delay in "
      "[delay - jitter, delay + jitter], then accepts it (so close packets reorder). Route "
      "packets to it with: iptables -A FORWARD -j NFQUEUE --queue-num Q. Needs root (or "
      "CAP_NET_ADMIN). SIGTERM releases what it holds, prints its counts and exits 0.",
      argc, argv, [&](CLI::App& app) {
        app.add_option("--queue", queue, "netfilter queue number")->check(CLI::Range(0u, 65535u));
        app.add_option("--delay-ms", delay_ms, "mean delay (ms)")->check(CLI::Range(0.0, 10000.0));
        app.add_option("--jitter-ms", jitter_ms, "half the width of the uniform spread (ms)")
            ->check(CLI::Range(0.0, 10000.0));
        app.add_option("--seed", seed, "seed of the delays' random draw");
        return std::vector<lungstream::program::Command>{
            {&app, [&] {
               if (jitter_ms > delay_ms) {
                 spdlog::error("--jitter-ms {} is more than --delay-ms {}", jitter_ms, delay_ms);
                 return lungstream::program::kExitBadInput;
               }
               return run(queue, delay_ms, jitter_ms, seed);
             }}};
      });
}
