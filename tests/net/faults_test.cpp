// One server and three clients on hosts of their own (network namespaces
// behind a router namespace), discovering each other by unicast with
// deploy/dds/unicast.xml, while the router drops packets, partitions a client
// or the server is killed. Needs root. Each test its own domain (180-189) and
// its own subnets, so tests may run in parallel.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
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
    return {"CYCLONEDDS_URI=file://" LUNGSTREAM_UNICAST_PROFILE, "LUNGSTREAM_DDS_PEER=" + peer};
  }

  void start_server() {
    const std::vector<std::string> command{
        LUNGSTREAM_SERVER_BIN, "--domain", std::to_string(domain_), "--stream-id", "ward",
        "--mesh", "builtin:20000", "--rate-hz", std::to_string(kRateHz), "--keyframe-interval-s",
        std::to_string(kKeyframeIntervalS), "--metrics-interval-s", "5"};
    const std::string log = out_ + "/server-" + std::to_string(++server_runs_) + ".log";
    server_ = Process::spawn(lab_->in_host("server", dds_env("127.0.0.1"), command), log);
  }

  void start_clients() {
    for (const std::string& c : kClients) {
      const std::vector<std::string> command{LUNGSTREAM_CLIENT_BIN, "--domain", std::to_string(domain_),
                                             "--stream-id", "ward", "--stats-json",
                                             out_ + "/" + c + ".json", "--trace-csv",
                                             out_ + "/" + c + ".csv"};
      clients_.push_back(Process::spawn(
          lab_->in_host(c, dds_env(lab_->address("server")), command), out_ + "/" + c + ".log"));
    }
  }

  void wait_until_every_client_follows() {
    for (Process& c : clients_)
      ASSERT_TRUE(wait_for_log(c.log_path(), "-> following")) << read_file(c.log_path());
  }

  // Stops the clients (SIGTERM) and returns their --stats-json.
  std::vector<nlohmann::json> stop_clients() {
    std::vector<nlohmann::json> stats;
    for (Process& c : clients_) c.signal(SIGTERM);
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      EXPECT_EQ(clients_[i].wait(20s), 0) << read_file(clients_[i].log_path());
      std::ifstream in(out_ + "/" + kClients[i] + ".json");
      stats.push_back(nlohmann::json::parse(in, nullptr, false));
    }
    return stats;
  }

  // Verified frames over the frames of the client's seq range, from one
  // second after its first verified frame (joining is not what is measured).
  double verified_share(std::size_t client) const {
    std::ifstream in(out_ + "/" + kClients[client] + ".csv");
    std::string line;
    std::vector<std::uint64_t> seqs;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) seqs.push_back(std::stoull(line));
    if (seqs.empty()) return 0;
    const std::uint64_t from = seqs.front() + kRateHz, last = seqs.back();
    if (last < from) return 0;
    const auto counted = std::count_if(seqs.begin(), seqs.end(), [&](auto q) { return q >= from; });
    return static_cast<double>(counted) / static_cast<double>(last - from + 1);
  }

  void report(const nlohmann::json& s, std::size_t client) const {
    std::printf("%s: %.1f%% verified after its first second (%d in all, seq %d..%d), %d gaps, "
                "%d keyframe requests, steady p99 %.1f ms\n",
                kClients[client].c_str(), 100 * verified_share(client), s["frames_verified"].get<int>(),
                s["first_seq"].get<int>(), s["last_seq"].get<int>(), s["gaps"].get<int>(),
                s["keyframe_requests"].get<int>(), s["steady_latency_ms"]["p99"].get<double>());
  }

  std::uint32_t domain_ = 0;
  std::string out_;
  std::optional<NetworkLab> lab_;
  std::optional<Process> server_;
  std::vector<Process> clients_;  // declared after lab_: they go before the network
  int server_runs_ = 0;
};

TEST_F(NetworkFaults, FivePercentLossEveryClientVerifiesNinetyFivePercent) {
  start_lab(10, 180);
  if (IsSkipped() || HasFatalFailure()) return;
  ASSERT_TRUE(lab_->drop_randomly(0.05));  // from discovery on, both ways
  start_server();
  start_clients();
  wait_until_every_client_follows();
  std::this_thread::sleep_for(8s);  // the run under loss
  const auto stats = stop_clients();
  for (std::size_t i = 0; i < stats.size(); ++i) {
    ASSERT_TRUE(stats[i].is_object()) << read_file(clients_[i].log_path());
    report(stats[i], i);
    EXPECT_GE(verified_share(i), 0.95) << kClients[i];
    EXPECT_EQ(stats[i]["checksum_failures"], 0) << kClients[i];
  }
}

TEST_F(NetworkFaults, AClientPartitionedForFiveSecondsIsBackAfterItHeals) {
  start_lab(20, 181);
  if (IsSkipped() || HasFatalFailure()) return;
  start_server();
  start_clients();
  wait_until_every_client_follows();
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
