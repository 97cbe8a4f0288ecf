// One server and three clients on hosts of their own (network namespaces
// behind a router namespace), discovering each other by unicast with
// deploy/dds/unicast.xml, while the router drops packets, partitions a
// client, delays and reorders packets, or the server is killed. Needs root.
// Each test its own domain (180-189) and its own subnets, so tests may run in
// parallel. LUNGSTREAM_NET_DDS_CONFIG, when set, is a Cyclone XML fragment
// every process adds to the profile (how docs/deployment.md compares the
// heartbeat period under loss); LUNGSTREAM_NET_MESH another mesh;
// LUNGSTREAM_NET_SERVER_ARGS and LUNGSTREAM_NET_CLIENT_ARGS, flags separated
// by spaces, are appended to the server's and to every client's command line
// (how it compares the frame topic's QoS: --frame-history, --frame-delivery).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "network_lab.h"
#include "process.h"

namespace lungstream::testing {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::vector<std::string> kClients{"c1", "c2", "c3"};
constexpr auto kEventTimeout = 20s;
constexpr double kKeyframeIntervalS = 1.0;
constexpr int kRateHz = 30;
constexpr int kDelayQueue = 7;  // the router's NFQUEUE number
constexpr double kDelayMs = 20, kJitterMs = 5;

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++count;
  return count;
}

// Waits until `needle` occurs more than `before` times in the log; the
// seconds it took, or nullopt at the timeout.
std::optional<double> wait_for_log(const std::string& log, const std::string& needle,
                                   std::size_t before = 0) {
  const Clock::time_point start = Clock::now();
  while (Clock::now() - start < kEventTimeout) {
    if (occurrences(read_file(log), needle) > before)
      return std::chrono::duration<double>(Clock::now() - start).count();
    std::this_thread::sleep_for(20ms);
  }
  return std::nullopt;
}

class NetworkFaults : public ::testing::Test {
 protected:
  // subnet_base and domain are the test's own.
  void start_lab(int subnet_base, std::uint32_t domain) {
    if (::geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
    domain_ = domain;
    out_ = std::string(LUNGSTREAM_TEST_OUT) + "/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    ASSERT_TRUE(run_command("rm -rf '" + out_ + "' && mkdir -p '" + out_ + "'"));
    std::string error;
    std::vector<std::string> hosts{"server"};
    hosts.insert(hosts.end(), kClients.begin(), kClients.end());
    auto lab = NetworkLab::create(hosts, subnet_base, error);
    ASSERT_TRUE(lab) << "cannot build the network: " << error;
    lab_.emplace(std::move(*lab));
  }

  std::vector<std::string> dds_env(const std::string& peer) const {
    std::string uri = "CYCLONEDDS_URI=file://" LUNGSTREAM_UNICAST_PROFILE;
    if (const char* extra = std::getenv("LUNGSTREAM_NET_DDS_CONFIG")) uri += std::string(",") + extra;
    return {uri, "LUNGSTREAM_DDS_PEER=" + peer};
  }

  // LUNGSTREAM_NET_MESH, when set, replaces the 20k-vertex lung (how
  // docs/deployment.md measures the delay at 100k vertices).
  static std::string mesh() {
    const char* chosen = std::getenv("LUNGSTREAM_NET_MESH");
    return chosen != nullptr ? chosen : "builtin:20000";
  }

  // command followed by the flags in the environment variable `name`,
  // split at spaces.
  static std::vector<std::string> with_extra_args(std::vector<std::string> command,
                                                  const char* name) {
    const char* extra = std::getenv(name);
    std::istringstream words(extra != nullptr ? extra : "");
    for (std::string word; words >> word;) command.push_back(word);
    return command;
  }

  void start_server() {
    const std::vector<std::string> command = with_extra_args(
        {LUNGSTREAM_SERVER_BIN, "--domain", std::to_string(domain_), "--stream-id", "ward",
         "--mesh", mesh(), "--rate-hz", std::to_string(kRateHz), "--keyframe-interval-s",
         std::to_string(kKeyframeIntervalS), "--metrics-interval-s", "5"},
        "LUNGSTREAM_NET_SERVER_ARGS");
    const std::string log = out_ + "/server-" + std::to_string(++server_runs_) + ".log";
    server_ = Process::spawn(lab_->in_host("server", dds_env("127.0.0.1"), command), log);
  }

  // run: a prefix of the clients' files, for a test that starts them twice.
  void start_clients(const std::string& run = "") {
    clients_.clear();
    run_ = run;
    clients_started_ = Clock::now();
    for (const std::string& c : kClients) {
      const std::vector<std::string> command = with_extra_args(
          {LUNGSTREAM_CLIENT_BIN, "--domain", std::to_string(domain_), "--stream-id", "ward",
           "--stats-json", client_file(c, ".json"), "--trace-csv", client_file(c, ".csv")},
          "LUNGSTREAM_NET_CLIENT_ARGS");
      clients_.push_back(Process::spawn(
          lab_->in_host(c, dds_env(lab_->address("server")), command), client_file(c, ".log")));
    }
  }

  std::string client_file(const std::string& client, const std::string& suffix) const {
    return out_ + "/" + run_ + client + suffix;
  }

  // The router holds every forwarded packet kDelayMs +- kJitterMs.
  void start_delay() {
    const std::vector<std::string> command{
        LUNGSTREAM_DELAY_RELAY_BIN, "--queue", std::to_string(kDelayQueue), "--delay-ms",
        std::to_string(kDelayMs), "--jitter-ms", std::to_string(kJitterMs)};
    relay_ = Process::spawn(lab_->in_router(command), out_ + "/relay.log");
    ASSERT_TRUE(wait_for_log(relay_->log_path(), "ready on queue")) << read_file(relay_->log_path());
    ASSERT_TRUE(lab_->forward_through_queue(kDelayQueue));
    std::printf("delay: lungstream_delay_relay on the router's NFQUEUE %d (this kernel has no "
                "netem), %.0f +- %.0f ms uniform\n", kDelayQueue, kDelayMs, kJitterMs);
  }

  void wait_until_every_client_follows() {
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      ASSERT_TRUE(wait_for_log(clients_[i].log_path(), "-> following")) << read_file(clients_[i].log_path());
      std::printf("%s follows %.2f s after the clients started\n", kClients[i].c_str(),
                  std::chrono::duration<double>(Clock::now() - clients_started_).count());
    }
  }

  // Stops the clients (SIGTERM) and returns their --stats-json.
  std::vector<nlohmann::json> stop_clients() {
    std::vector<nlohmann::json> stats;
    for (Process& c : clients_) c.signal(SIGTERM);
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      EXPECT_EQ(clients_[i].wait(20s), 0) << read_file(clients_[i].log_path());
      std::ifstream in(client_file(kClients[i], ".json"));
      stats.push_back(nlohmann::json::parse(in, nullptr, false));
    }
    return stats;
  }

  // The seqs of the client's verified frames, in order (its --trace-csv).
  std::vector<std::uint64_t> verified_seqs(std::size_t client) const {
    std::ifstream in(client_file(kClients[client], ".csv"));
    std::string line;
    std::vector<std::uint64_t> seqs;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) seqs.push_back(std::stoull(line));
    std::sort(seqs.begin(), seqs.end());
    return seqs;
  }

  // Verified frames over the frames of the client's seq range, from one
  // second after its first verified frame (joining is not what is measured).
  double verified_share(std::size_t client) const {
    const std::vector<std::uint64_t> seqs = verified_seqs(client);
    if (seqs.empty()) return 0;
    const std::uint64_t from = seqs.front() + kRateHz, last = seqs.back();
    if (last < from) return 0;
    const auto counted = std::count_if(seqs.begin(), seqs.end(), [&](auto q) { return q >= from; });
    return static_cast<double>(counted) / static_cast<double>(last - from + 1);
  }

  // The breaks in the client's prediction chain from one second after its
  // first verified frame (before, the gap between the stored keyframe and
  // the live frames is the join): for each run of frames it never verified,
  // how many (over kRateHz, the stream time it showed nothing new).
  std::vector<std::uint64_t> breaks(std::size_t client) const {
    const std::vector<std::uint64_t> seqs = verified_seqs(client);
    std::vector<std::uint64_t> missing;
    for (std::size_t i = 1; i < seqs.size(); ++i)
      if (seqs[i - 1] >= seqs.front() + kRateHz && seqs[i] > seqs[i - 1] + 1)
        missing.push_back(seqs[i] - seqs[i - 1] - 1);
    return missing;
  }

  void report(const nlohmann::json& s, std::size_t client) const {
    std::printf("%s: %.1f%% verified after its first second (%d in all, seq %d..%d), %d gaps, "
                "%d keyframe requests, steady p99 %.1f ms\n",
                kClients[client].c_str(), 100 * verified_share(client), s["frames_verified"].get<int>(),
                s["first_seq"].get<int>(), s["last_seq"].get<int>(), s["gaps"].get<int>(),
                s["keyframe_requests"].get<int>(), s["steady_latency_ms"]["p99"].get<double>());
    const std::vector<std::uint64_t> missing = breaks(client);
    if (!missing.empty())
      std::printf("%s: the longest break %llu frames (%.2f s of stream time)\n", kClients[client].c_str(),
                  static_cast<unsigned long long>(*std::max_element(missing.begin(), missing.end())),
                  static_cast<double>(*std::max_element(missing.begin(), missing.end())) / kRateHz);
  }

  std::uint32_t domain_ = 0;
  std::string out_;
  std::optional<NetworkLab> lab_;
  std::optional<Process> server_;
  std::vector<Process> clients_;  // declared after lab_: they go before the network
  std::optional<Process> relay_;
  std::string run_;
  Clock::time_point clients_started_;
  int server_runs_ = 0;
};

TEST_F(NetworkFaults, FivePercentLossEveryClientVerifiesNinetyFivePercent) {
  start_lab(10, 180);
  if (IsSkipped() || HasFatalFailure()) return;
  ASSERT_TRUE(lab_->drop_randomly(0.05));  // from discovery on, both ways
  start_server();
  start_clients();
  wait_until_every_client_follows();
  if (HasFatalFailure()) return;
  std::this_thread::sleep_for(8s);  // the run under loss
  const auto stats = stop_clients();
  for (std::size_t i = 0; i < stats.size(); ++i) {
    ASSERT_TRUE(stats[i].is_object()) << read_file(clients_[i].log_path());
    report(stats[i], i);
    EXPECT_GE(verified_share(i), 0.95) << kClients[i];
    EXPECT_EQ(stats[i]["checksum_failures"], 0) << kClients[i];
    // Each break is repaired within one keyframe interval: the next keyframe
    // (or a retransmission) ends it.
    for (const std::uint64_t missing : breaks(i))
      EXPECT_LE(static_cast<double>(missing), kKeyframeIntervalS * kRateHz) << kClients[i];
  }
}

TEST_F(NetworkFaults, TwentyMsDelayWithReorderingRaisesLatencyAndEveryClientKeepsVerifying) {
  start_lab(40, 184);
  if (IsSkipped() || HasFatalFailure()) return;
  start_server();
  start_clients("direct-");
  wait_until_every_client_follows();
  if (HasFatalFailure()) return;
  std::this_thread::sleep_for(3s);  // the latency without the delay
  const auto direct = stop_clients();
  start_delay();
  if (HasFatalFailure()) return;
  start_clients("delayed-");
  wait_until_every_client_follows();
  if (HasFatalFailure()) return;
  std::this_thread::sleep_for(5s);  // the run under delay
  const auto delayed = stop_clients();
  relay_->signal(SIGTERM);
  EXPECT_EQ(relay_->wait(10s), 0) << read_file(relay_->log_path());
  const std::string relay_log = read_file(relay_->log_path());
  std::printf("%s", relay_log.c_str());
  const std::size_t reordered_at = relay_log.find(" reordered");
  ASSERT_NE(reordered_at, std::string::npos) << relay_log;
  const std::size_t number_at = relay_log.rfind(' ', reordered_at - 1) + 1;
  EXPECT_GT(std::stoull(relay_log.substr(number_at, reordered_at - number_at)), 0u)
      << "packets closer than 2 x jitter leave out of order";
  for (std::size_t i = 0; i < kClients.size(); ++i) {
    ASSERT_TRUE(direct[i].is_object() && delayed[i].is_object()) << read_file(clients_[i].log_path());
    report(delayed[i], i);
    const double before = direct[i]["steady_latency_ms"]["p50"].get<double>();
    const double after = delayed[i]["steady_latency_ms"]["p50"].get<double>();
    std::printf("%s: steady latency p50 %.1f ms direct, %.1f ms delayed (p99 %.1f)\n",
                kClients[i].c_str(), before, after, delayed[i]["steady_latency_ms"]["p99"].get<double>());
    EXPECT_GE(verified_share(i), 0.95) << kClients[i];
    EXPECT_EQ(delayed[i]["checksum_failures"], 0) << kClients[i];
    EXPECT_GE(after, before + 15) << kClients[i] << ": the delay shows in the latency";
  }
}

TEST_F(NetworkFaults, AClientPartitionedForFiveSecondsIsBackAfterItHeals) {
  start_lab(20, 181);
  if (IsSkipped() || HasFatalFailure()) return;
  start_server();
  start_clients();
  wait_until_every_client_follows();
  if (HasFatalFailure()) return;
  const std::string& cut_log = clients_[0].log_path();
  ASSERT_TRUE(lab_->partition("c1"));
  ASSERT_TRUE(wait_for_log(cut_log, "following -> stale")) << read_file(cut_log);
  std::this_thread::sleep_for(5s);  // the partition
  const std::size_t followed = occurrences(read_file(cut_log), "-> following");
  ASSERT_TRUE(lab_->heal("c1"));
  const auto back = wait_for_log(cut_log, "-> following", followed);
  ASSERT_TRUE(back) << read_file(cut_log);
  std::printf("c1 follows again %.2f s after the partition healed (keyframe interval %.1f s)\n",
              *back, kKeyframeIntervalS);
  const auto stats = stop_clients();
  for (std::size_t i = 0; i < stats.size(); ++i) {
    ASSERT_TRUE(stats[i].is_object()) << read_file(clients_[i].log_path());
    report(stats[i], i);
    EXPECT_EQ(stats[i]["checksum_failures"], 0) << kClients[i];
    if (i > 0) {
      EXPECT_GE(verified_share(i), 0.95) << kClients[i] << " was not cut off";
    }
  }
}

TEST_F(NetworkFaults, AKilledServerIsReportedLostAndFollowedAgainWhenItReturns) {
  start_lab(30, 182);
  if (IsSkipped() || HasFatalFailure()) return;
  start_server();
  start_clients();
  wait_until_every_client_follows();
  if (HasFatalFailure()) return;
  server_->signal(SIGKILL);  // no goodbye: only the lease tells
  ASSERT_EQ(server_->wait(10s), 128 + SIGKILL);
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    const auto lost = wait_for_log(clients_[i].log_path(), "-> lost");
    ASSERT_TRUE(lost) << read_file(clients_[i].log_path());
    std::printf("%s reports the server lost %.2f s after the kill\n", kClients[i].c_str(), *lost);
  }
  start_server();
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    const auto back = wait_for_log(clients_[i].log_path(), "-> following", 1);
    ASSERT_TRUE(back) << read_file(clients_[i].log_path());
    std::printf("%s follows the restarted server after %.2f s\n", kClients[i].c_str(), *back);
  }
  const auto stats = stop_clients();
  for (std::size_t i = 0; i < stats.size(); ++i) {
    ASSERT_TRUE(stats[i].is_object());
    ASSERT_GE(stats[i]["streams"].size(), 2u) << "both server runs followed: " << stats[i].dump();
    EXPECT_GT(stats[i]["streams"].back()["frames_verified"].get<int>(), 0);
  }
  server_->signal(SIGTERM);
  EXPECT_EQ(server_->wait(20s), 0) << read_file(server_->log_path());
}

}  // namespace
}  // namespace lungstream::testing
