// lungstream-breath: the reference breathing-sensor gateway. `publish`
// replays a trace CSV onto lungstream/v1/breath in real time, for a
// lungstream-server run with --breathing dds.
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <memory>

#include "breath_publisher.h"
#include "lungstream/program/program.h"
#include "lungstream/proto/security.h"

namespace lungstream::breath {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

constexpr const char* kDescription =
    "lungstream-breath: the reference breathing-sensor gateway.\n"
    "  publish FILE.csv  replays a trace onto lungstream/v1/breath in real time\n"
    "                    (BreathSamples, a batch of samples per message), for\n"
    "                    lungstream-server --breathing dds --stream-id ID.\n"
    "The CSV: a header row, then one sample per row. Columns, in any order: time_s\n"
    "(seconds, strictly increasing, at most 2000 rows a second, gaps allowed) and\n"
    "exactly one of volume_ml (lung volume above any baseline), flow_ml_s or\n"
    "flow_l_min (into the patient positive), optionally pressure_cmh2o. Any other\n"
    "column is refused; blank lines and lines starting with # are skipped. Limits:\n"
    "|volume| and |flow| at most 20000 (ml, ml/s), |pressure| 200 cmH2O.\n"
    "Each sample is stamped with the instant it is due on this machine's\n"
    "monotonic clock; the server maps that clock to its own.\n"
    "Exit codes: 0 the trace was sent (or SIGINT/SIGTERM), 1 DDS failed, 2 a bad\n"
    "option or trace file (one error line naming the file, line and problem).";

struct Options {
  std::string csv;
  PublishOptions publish;
  int domain = -1;
};

int publish(const Options& o) {
  if (!(o.publish.speed > 0 && o.publish.speed <= 100))
    return program::report(invalid_argument("--speed must be in (0, 100]"));
  if (!(o.publish.batch_ms >= 1 && o.publish.batch_ms <= 1000))
    return program::report(invalid_argument("--batch-ms must be in [1, 1000]"));
  auto trace = pv::read_breath_trace_csv(o.csv);
  if (!trace) return program::report(trace.error());
  PublishOptions p = o.publish;
  if (o.domain >= 0) p.domain = static_cast<std::uint32_t>(o.domain);
  if (!p.security_dir.empty())
    if (auto status = dds::check_security_folder(
            p.security_dir, o.domain >= 0 ? std::optional(p.domain) : std::nullopt);
        !status)
      return program::report(status.error());
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  spdlog::info("publishing {} ({} samples over {:.1f} s) to stream {} at {}x{}", o.csv,
               trace->size(), trace->back().time_s - trace->front().time_s, p.stream_id, p.speed,
               p.loop ? ", looped" : "");
  auto counts = publish_trace(*trace, p, g_stop);
  if (!counts) return program::report(counts.error());
  spdlog::info("sent {} samples in {} messages ({} loops)", counts->samples, counts->messages,
               counts->loops);
  return program::kExitOk;
}

}  // namespace
}  // namespace lungstream::breath

int main(int argc, char** argv) {
  using namespace lungstream;
  auto o = std::make_shared<breath::Options>();
  return program::run_program(
      "lungstream-breath", breath::kDescription, argc, argv, [o](CLI::App& app) {
        CLI::App* cmd = app.add_subcommand("publish", "Replay a trace CSV onto lungstream/v1/breath");
        cmd->add_option("FILE.csv", o->csv, "The trace (columns above)")->required();
        cmd->add_option("--stream-id", o->publish.stream_id, "The server's stream id")
            ->capture_default_str();
        cmd->add_option("--sensor-id", o->publish.sensor_id, "This sensor's name")
            ->capture_default_str();
        cmd->add_option("--domain", o->domain, "DDS domain id (default: Cyclone's default)")
            ->check(CLI::Range(0, 232));
        cmd->add_option("--speed", o->publish.speed, "Playback speed (2: twice real time)")
            ->capture_default_str();
        cmd->add_flag("--loop", o->publish.loop, "Start over at the end, until signalled");
        cmd->add_option("--batch-ms", o->publish.batch_ms,
                        "One message per this many ms, with the samples due by then")
            ->capture_default_str();
        cmd->add_option("--dds-config", o->publish.dds_config,
                        "Cyclone DDS configuration, XML or file://PATH (default: CYCLONEDDS_URI)");
        cmd->add_option("--security", o->publish.security_dir,
                        "DDS Security: this gateway's folder from deploy/security/make-pki.sh "
                        "(default: unsecured)");
        app.require_subcommand(1);
        return std::vector<program::Command>{{cmd, [o] { return breath::publish(*o); }}};
      });
}
