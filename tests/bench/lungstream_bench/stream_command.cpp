// lungstream-bench stream: the main job measured end to end. For each mesh
// size and client count it runs lungstream-server and that many
// lungstream-client processes over loopback DDS, then reads their --stats-json:
// the server's cost per frame (deform, quantize, encode, publish) and the
// clients' latency from the server's timestamp to a decoded, verified frame.
// With --security every configuration runs twice, unsecured and with DDS
// Security (a PKI made for the run), so the cost of security is measured in
// one run.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "commands.h"
#include "loopback_capture.h"
#include "memory_floor.h"
#include "lungstream/sdk/client.h"
#include "process.h"
#include "stream_watch.h"

namespace lungstream::bench {
namespace {

using namespace std::chrono_literals;
using Json = nlohmann::ordered_json;
using testing::Process;

struct StreamOptions {
  std::vector<std::uint32_t> vertices{100000, 1000000};
  std::vector<int> clients{1, 8};
  double seconds = 10;
  double rate_hz = 60;
  std::uint32_t domain = 230;
  std::string out = "out/bench-stream";
  std::string dds_config = std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE;
  std::string deformer = "auto";
  bool json = false;
  bool security = false;
};

// A PKI for the secured runs: the server and one headset per client, plus the
// watcher's.
std::string make_pki(const StreamOptions& o) {
  const std::filesystem::path dir = std::filesystem::path(o.out) / "pki";
  std::filesystem::remove_all(dir);
  const int headsets = *std::max_element(o.clients.begin(), o.clients.end()) + 1;
  const std::string command = std::string(LUNGSTREAM_MAKE_PKI) + " " + dir.string() +
                              " --days 1 --headsets " + std::to_string(headsets) + " >/dev/null";
  if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
  return dir.string();
}

// The --security arguments of one participant, none when pki is empty.
std::vector<std::string> security(const std::string& pki, const std::string& participant) {
  if (pki.empty()) return {};
  return {"--security", pki + "/" + participant};
}

Json read_json(const std::string& path) {
  const std::string text = testing::read_file(path);
  if (text.empty()) throw std::runtime_error("no statistics in " + path);
  return Json::parse(text);
}

bool wait_for_stream(const StreamOptions& o, const std::vector<std::string>& security_args,
                     std::chrono::seconds limit) {
  sdk::ClientOptions co;
  co.domain = o.domain;
  co.stream_id = "bench";
  co.dds_config = o.dds_config;
  if (!security_args.empty()) co.security_dir = security_args.back();
  auto watcher = testing::watch_stream(co, limit);
  if (!watcher) throw std::runtime_error(watcher.error().message);
  return (*watcher)->latest() != nullptr;
}

// One configuration: a server, `clients` clients for o.seconds; secured with
// the folders of pki unless it is empty, then on the domain below o.domain
// (this process's watcher would need security on a domain it joined secured).
Json run_one(const StreamOptions& options, std::uint32_t vertices, int clients,
             const std::string& pki) {
  StreamOptions o = options;
  if (!pki.empty()) o.domain -= 1;
  const std::filesystem::path dir =
      std::filesystem::path(o.out) /
      (std::to_string(vertices) + "-" + std::to_string(clients) + (pki.empty() ? "" : "-secured"));
  std::filesystem::create_directories(dir);
  const auto file = [&](const std::string& name) { return (dir / name).string(); };
  spdlog::info("builtin:{} with {} client(s), {} s at {} Hz (logs in {})", vertices, clients,
               o.seconds, o.rate_hz, dir.string());
  std::vector<std::string> server_argv{LUNGSTREAM_SERVER_BIN,
                                       "--mesh",
                                       "builtin:" + std::to_string(vertices),
                                       "--rate-hz",
                                       std::to_string(o.rate_hz),
                                       "--domain",
                                       std::to_string(o.domain),
                                       "--stream-id",
                                       "bench",
                                       "--deformer",
                                       o.deformer,
                                       "--dds-config",
                                       o.dds_config,
                                       "--stats-json",
                                       file("server.json")};
  for (std::string& a : security(pki, "server")) server_argv.push_back(std::move(a));
  Process server = Process::spawn(server_argv, file("server.log"));
  if (!wait_for_stream(o, security(pki, "headset-" + std::to_string(clients + 1)), 300s))
    throw std::runtime_error("the server never streamed; see " + file("server.log"));
  std::vector<Process> running;
  std::optional<LoopbackCapture> capture;
  if (o.security) capture.emplace(o.domain, file("loopback.pcap"));
  for (int i = 0; i < clients; ++i) {
    std::vector<std::string> argv{LUNGSTREAM_CLIENT_BIN,
                                  "--domain",
                                  std::to_string(o.domain),
                                  "--stream-id",
                                  "bench",
                                  "--dds-config",
                                  o.dds_config,
                                  "--duration-s",
                                  std::to_string(o.seconds),
                                  "--stats-json",
                                  file("client" + std::to_string(i) + ".json"),
                                  "--quiet"};
    for (std::string& a : security(pki, "headset-" + std::to_string(i + 1)))
      argv.push_back(std::move(a));
    running.push_back(Process::spawn(argv, file("client" + std::to_string(i) + ".log")));
  }
  for (Process& c : running)
    if (c.wait(std::chrono::seconds(static_cast<int>(o.seconds) + 120)) != 0)
      throw std::runtime_error("a client failed; see " + c.log_path());
  const double wire_bytes = capture ? capture->stop() : 0;
  server.signal(SIGTERM);
  if (server.wait(60s) != 0) throw std::runtime_error("the server failed; see " + file("server.log"));

  const Json s = read_json(file("server.json"));
  Json row;
  row["vertices"] = s["vertices"];
  row["clients"] = clients;
  row["deformer"] = s["deformer"];
  row["server_frame_ms_p50"] = s["total_ms"]["p50"];
  row["server_frame_ms_p99"] = s["total_ms"]["p99"];
  // CPU time per frame: what a frame costs the server, contention aside.
  row["server_cpu_ms_mean"] = s["cpu_ms"]["mean"];
  row["server_cpu_ms_p99"] = s["cpu_ms"]["p99"];
  // The bytes a frame must touch: the CPU deformer reads the model (18 B a
  // vertex) and writes positions and integers (24 B), the encoder reads the
  // frame and its reference (24 B). A memcpy of half of them moves them all;
  // its CPU time is the floor of the server's CPU time.
  const double floor_ms = memcpy_floor(std::size_t{33} * vertices).cpu_ms;
  row["floor_ms"] = floor_ms;
  row["server_cpu_to_floor"] = s["cpu_ms"]["mean"].get<double>() / floor_ms;
  for (const char* stage : {"deform_ms", "quantize_ms", "encode_ms", "publish_ms"})
    row[std::string(stage) + "_mean"] = s[stage]["mean"];
  row["publish_ms_p99"] = s["publish_ms"]["p99"];
  row["frames_published"] = s["frames_published"];
  row["frames_skipped"] = s["frames_skipped"];
  row["bytes_per_frame_mean"] = s["bytes_per_frame_mean"];
  row["security"] = !pki.empty();
  // Every UDP datagram of the domain while the clients ran (frames, their
  // RTPS headers, encryption, acknowledgements, repairs), per frame of that
  // time; measured with --security only (it needs root for tcpdump).
  row["wire_bytes_per_frame"] = wire_bytes / (o.seconds * o.rate_hz);
  double p50 = 0, p99 = 0, max = 0, steady_p99 = 0, verified_share = 1;
  for (int i = 0; i < clients; ++i) {
    const Json c = read_json(file("client" + std::to_string(i) + ".json"));
    p50 = std::max(p50, c["latency_ms"]["p50"].get<double>());
    p99 = std::max(p99, c["latency_ms"]["p99"].get<double>());
    max = std::max(max, c["latency_ms"]["max"].get<double>());
    steady_p99 = std::max(steady_p99, c["steady_latency_ms"]["p99"].get<double>());
    if (!c["first_seq"].is_null()) {
      const double span = c["last_seq"].get<double>() - c["first_seq"].get<double>() + 1;
      verified_share = std::min(verified_share, c["frames_verified"].get<double>() / span);
    } else {
      verified_share = 0;
    }
  }
  // The worst client's numbers: every headset in the room must see it.
  row["latency_ms_p50"] = p50;
  row["latency_ms_p99"] = p99;
  row["latency_ms_max"] = max;
  row["steady_latency_ms_p99"] = steady_p99;
  row["verified_share_min"] = verified_share;
  return row;
}

int run_stream(const StreamOptions& o) {
  if (o.security && o.domain == 0)
    return report(
        invalid_argument("stream: --security needs --domain >= 1 (secured runs use DOMAIN - 1)"));
  if (!(o.seconds > 0) || !(o.rate_hz > 0) || o.vertices.empty() || o.clients.empty())
    return report(invalid_argument("stream: --seconds and --rate-hz must be > 0, lists not empty"));
  for (int c : o.clients)
    if (c < 1 || c > 64) return report(invalid_argument("stream: --clients must be in [1, 64]"));
  const std::string pki = o.security ? make_pki(o) : std::string{};
  Json rows = Json::array();
  for (std::uint32_t v : o.vertices)
    for (int c : o.clients) {
      rows.push_back(run_one(o, v, c, {}));
      if (o.security) rows.push_back(run_one(o, v, c, pki));
    }
  if (o.json) {
    std::puts(rows.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%9s %7s %8s %8s | %11s %11s %9s %9s %9s %9s %9s %9s %9s %11s | %9s %9s %9s %10s %8s\n",
              "vertices", "clients", "deformer", "security", "frame p50", "frame p99", "cpu", "floor",
              "cpu/floor", "deform", "quantize", "encode", "publish", "wire B/frame", "lat p50", "lat p99",
              "lat max", "steady p99", "verified");
  for (const Json& r : rows)
    std::printf(
        "%9u %7d %8s %8s | %8.2f ms %8.2f ms %6.2f ms %6.2f ms %9.2f %6.2f ms %6.2f ms %6.2f ms %6.2f ms "
        "%11.0f | %6.2f ms %6.2f ms %6.2f ms %7.2f ms %7.1f%%\n",
        r["vertices"].get<unsigned>(), r["clients"].get<int>(),
        r["deformer"].get<std::string>().c_str(), r["security"].get<bool>() ? "on" : "off",
        r["server_frame_ms_p50"].get<double>(), r["server_frame_ms_p99"].get<double>(),
        r["server_cpu_ms_mean"].get<double>(), r["floor_ms"].get<double>(),
        r["server_cpu_to_floor"].get<double>(), r["deform_ms_mean"].get<double>(),
        r["quantize_ms_mean"].get<double>(), r["encode_ms_mean"].get<double>(),
        r["publish_ms_mean"].get<double>(), r["wire_bytes_per_frame"].get<double>(),
        r["latency_ms_p50"].get<double>(), r["latency_ms_p99"].get<double>(),
        r["latency_ms_max"].get<double>(), r["steady_latency_ms_p99"].get<double>(),
        100 * r["verified_share_min"].get<double>());
  return kExitOk;
}

}  // namespace

Command add_stream_command(CLI::App& program) {
  auto options = std::make_shared<StreamOptions>();
  CLI::App* app = program.add_subcommand(
      "stream", "Server and headless clients over loopback DDS: server cost and latency");
  app->add_option("--vertices", options->vertices, "Built-in lung sizes")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--clients", options->clients, "Client counts")->delimiter(',')->capture_default_str();
  app->add_option("--seconds", options->seconds, "How long the clients follow the stream")
      ->capture_default_str();
  app->add_option("--rate-hz", options->rate_hz, "Server frame rate")->capture_default_str();
  app->add_option("--domain", options->domain, "DDS domain id")->capture_default_str();
  app->add_option("--deformer", options->deformer, "Server deformer: cpu, vulkan or auto")
      ->capture_default_str();
  app->add_option("--dds-config", options->dds_config, "Cyclone DDS configuration")
      ->capture_default_str();
  app->add_option("--out", options->out, "Folder for the logs and statistics")->capture_default_str();
  app->add_flag("--json", options->json, "Print a JSON array instead of the table");
  app->add_flag("--security", options->security,
                "Run each configuration also with DDS Security (a PKI made in --out/pki, on "
                "domain DOMAIN - 1) and report both");
  return {app, [options] { return run_stream(*options); }};
}

}  // namespace lungstream::bench
