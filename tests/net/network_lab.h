// Network namespaces as hosts for the multi-host tests: a router namespace
// with one veth link to each host, host i on 10.213.<base + i>.0/24 (.1 the
// router, .2 the host), IPv4 forwarding in the router. Faults are iptables
// rules in the router's FORWARD chain: random loss (the statistic match),
// the partition of one host (DROP both ways), and delay: every forwarded
// packet sent to an NFQUEUE, where a program in the router's namespace
// (lungstream_delay_relay) holds it before accepting it. The lab removes every
// namespace it made when it goes, a failed test included.
//
// Contract: needs root, iproute2 and iptables. create() returns nullopt
// with the failing command in `error` when a namespace, link or rule cannot
// be made (what it made so far is removed).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace lungstream::testing {

class NetworkLab {
 public:
  // hosts: their names (a namespace each, prefixed with the lab's own tag);
  // subnet_base: the third octet of host 0's net, so labs in parallel never
  // share an address.
  static std::optional<NetworkLab> create(const std::vector<std::string>& hosts, int subnet_base,
                                          std::string& error);
  NetworkLab(NetworkLab&& other) noexcept;
  NetworkLab& operator=(NetworkLab&&) = delete;
  NetworkLab(const NetworkLab&) = delete;
  NetworkLab& operator=(const NetworkLab&) = delete;
  ~NetworkLab();

  std::string address(const std::string& host) const;  // its 10.213.x.2
  // argv that runs `command` inside host's namespace with extra environment
  // variables (NAME=value).
  std::vector<std::string> in_host(const std::string& host, const std::vector<std::string>& env,
                                   const std::vector<std::string>& command) const;
  // argv that runs `command` inside the router's namespace.
  std::vector<std::string> in_router(const std::vector<std::string>& command) const;

  // Faults on the router; each returns false (and logs the command) on failure.
  bool drop_randomly(double probability);
  bool partition(const std::string& host);
  bool heal(const std::string& host);
  // Every forwarded packet to netfilter queue `queue` (whoever reads it there
  // decides when it goes on; with no reader the kernel drops it).
  bool forward_through_queue(int queue);
  bool clear_faults();

 private:
  NetworkLab(std::string tag, std::vector<std::string> hosts, int subnet_base)
      : tag_(std::move(tag)), hosts_(std::move(hosts)), subnet_base_(subnet_base) {}
  std::string namespace_of(const std::string& host) const { return tag_ + "-" + host; }
  std::string router() const { return tag_ + "-router"; }
  std::string router_link(std::size_t index) const;
  std::size_t index_of(const std::string& host) const;
  static std::vector<std::string> exec_in(const std::string& ns, const std::vector<std::string>& command);
  bool run_in_router(const std::string& command) const;
  bool partition_rules(const std::string& action, const std::string& host);

  std::string tag_;
  std::vector<std::string> hosts_;
  int subnet_base_ = 0;
  bool owns_ = true;
};

// Runs a shell command; true when it exits 0 (its output goes to stderr).
bool run_command(const std::string& command);

}  // namespace lungstream::testing
