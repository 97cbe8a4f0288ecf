#include "network_lab.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace lungstream::testing {

bool run_command(const std::string& command) {
  const int rc = std::system((command + " 1>&2").c_str());
  if (rc != 0) std::fprintf(stderr, "network lab: failed (%d): %s\n", rc, command.c_str());
  return rc == 0;
}

std::optional<NetworkLab> NetworkLab::create(const std::vector<std::string>& hosts,
                                             int subnet_base, std::string& error) {
  // The pid keeps concurrent test binaries' namespaces and links apart.
  NetworkLab lab("ls" + std::to_string(::getpid()), hosts, subnet_base);
  std::vector<std::string> steps{"ip netns add " + lab.router(),
                                 "ip netns exec " + lab.router() + " ip link set lo up",
                                 "ip netns exec " + lab.router() + " sysctl -qw net.ipv4.ip_forward=1"};
  for (std::size_t i = 0; i < hosts.size(); ++i) {
    const std::string ns = lab.namespace_of(hosts[i]), link = lab.router_link(i);
    const std::string net = "10.213." + std::to_string(subnet_base + static_cast<int>(i));
    steps.insert(steps.end(),
                 {"ip netns add " + ns, "ip netns exec " + ns + " ip link set lo up",
                  "ip link add " + link + " netns " + lab.router() + " type veth peer name eth0 netns " + ns,
                  "ip netns exec " + lab.router() + " ip addr add " + net + ".1/24 dev " + link,
                  "ip netns exec " + lab.router() + " ip link set " + link + " up",
                  "ip netns exec " + ns + " ip addr add " + net + ".2/24 dev eth0",
                  "ip netns exec " + ns + " ip link set eth0 up",
                  "ip netns exec " + ns + " ip route add default via " + net + ".1"});
  }
  for (const std::string& step : steps) {
    if (!run_command(step)) {
      error = step;
      return std::nullopt;  // lab's destructor removes what was made
    }
  }
  return std::optional<NetworkLab>(std::move(lab));
}

NetworkLab::NetworkLab(NetworkLab&& other) noexcept
    : tag_(std::move(other.tag_)), hosts_(std::move(other.hosts_)),
      subnet_base_(other.subnet_base_), owns_(std::exchange(other.owns_, false)) {}

NetworkLab::~NetworkLab() {
  if (!owns_) return;
  // Deleting a namespace deletes its end of every veth link, and so the link.
  std::vector<std::string> namespaces{router()};
  for (const std::string& host : hosts_) namespaces.push_back(namespace_of(host));
  for (const std::string& ns : namespaces)
    if (std::system(("ip netns delete " + ns + " 2>/dev/null").c_str()) != 0) {
      // Not made yet when create() failed early: nothing to remove.
    }
}

std::string NetworkLab::router_link(std::size_t index) const {
  return "r" + std::to_string(index) + "-" + tag_;  // at most 15 bytes: Linux's limit
}

std::size_t NetworkLab::index_of(const std::string& host) const {
  for (std::size_t i = 0; i < hosts_.size(); ++i)
    if (hosts_[i] == host) return i;
  throw std::invalid_argument("network lab: no host " + host);
}

std::string NetworkLab::address(const std::string& host) const {
  return "10.213." + std::to_string(subnet_base_ + static_cast<int>(index_of(host))) + ".2";
}

std::vector<std::string> NetworkLab::exec_in(const std::string& ns,
                                             const std::vector<std::string>& command) {
  std::vector<std::string> argv{"/usr/sbin/ip", "netns", "exec", ns};
  argv.insert(argv.end(), command.begin(), command.end());
  return argv;
}

std::vector<std::string> NetworkLab::in_host(const std::string& host,
                                             const std::vector<std::string>& env,
                                             const std::vector<std::string>& command) const {
  std::vector<std::string> with_env{"/usr/bin/env"};
  with_env.insert(with_env.end(), env.begin(), env.end());
  with_env.insert(with_env.end(), command.begin(), command.end());
  return exec_in(namespace_of(host), with_env);
}

std::vector<std::string> NetworkLab::in_router(const std::vector<std::string>& command) const {
  return exec_in(router(), command);
}

bool NetworkLab::run_in_router(const std::string& command) const {
  return run_command("ip netns exec " + router() + " " + command);
}

bool NetworkLab::drop_randomly(double probability) {
  return run_in_router("iptables -A FORWARD -m statistic --mode random --probability " +
                   std::to_string(probability) + " -j DROP");
}

bool NetworkLab::partition_rules(const std::string& action, const std::string& host) {
  const std::string link = router_link(index_of(host));
  return run_in_router("iptables " + action + " FORWARD -i " + link + " -j DROP") &&
         run_in_router("iptables " + action + " FORWARD -o " + link + " -j DROP");
}

bool NetworkLab::partition(const std::string& host) { return partition_rules("-A", host); }
bool NetworkLab::heal(const std::string& host) { return partition_rules("-D", host); }
bool NetworkLab::forward_through_queue(int queue) {
  return run_in_router("iptables -A FORWARD -j NFQUEUE --queue-num " + std::to_string(queue));
}
bool NetworkLab::clear_faults() { return run_in_router("iptables -F FORWARD"); }

}  // namespace lungstream::testing
