#include "config.h"

#include <arpa/inet.h>
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "lungstream/proto/security.h"
#include "lungstream/pv/patient_options.h"
#include "pv_fit.h"

namespace lungstream::server {
namespace {

constexpr const char* kPrecedence =
    "Every flag can also be set in the environment as LUNGSTREAM_<FLAG> (--rate-hz is\n"
    "LUNGSTREAM_RATE_HZ, flags take 1 or 0) or in a TOML/INI file named by --config whose\n"
    "keys are the long flag names (rate-hz = 30, no-basis = true, weights = [1, 0.1]).\n"
    "Precedence: command line > environment > config file > defaults. --pv-fit values sit\n"
    "between the preset and any explicitly set patient flag.\n"
    "Exit codes: 0 stopped cleanly (SIGINT, SIGTERM or --duration-s), 1 an I/O or DDS\n"
    "failure, 2 a bad flag or input file.";

// The values as CLI11 sees them, before they are checked and resolved.
struct RawOptions {
  ServerConfig config;  // the fields CLI11 can fill directly
  std::string posture = "upright";
  std::string deformer = "auto";
  int domain = -1;
  int metrics_port = 0;
  bool no_basis = false;
  std::string breathing = "model";
  std::string config_file;
  pv::cli::PatientOptions patient;
};

void add_options(CLI::App& app, RawOptions& raw) {
  ServerConfig& c = raw.config;
  app.add_option("--config", raw.config_file,
                 "TOML/INI file of flag values (keys: long flag names)");
  app.add_flag("-q,--quiet", c.quiet, "Log only errors");

  const char* model = "Model";
  app.add_option("--mesh", c.mesh, "Mesh source: builtin[:VERTICES] or a mesh file")
      ->capture_default_str()
      ->group(model);
  app.add_option("--posture", raw.posture,
                 "Gravity axis: upright, supine, prone, left-lateral, right-lateral")
      ->capture_default_str()
      ->group(model);
  app.add_option("--step-mm", c.step_mm, "Quantization step, mm (max error step/2)")
      ->capture_default_str()
      ->group(model);
  app.add_flag("--no-basis", raw.no_basis,
               "No deformation basis: predicted frames use temporal prediction only")
      ->group(model);
  app.add_option("--fiducials", c.fiducials_csv,
                 "The model's fiducials for registration, CSV name,x_mm,y_mm,z_mm in the mesh's "
                 "frame (default: the mesh's landmarks)")
      ->group(model);

  const char* breathing = "Breathing";
  app.add_option("--pv-fit", c.pv_fit,
                 "Patient constants from `lungstream-pv fit --json` (explicit flags win)")
      ->group(breathing);
  raw.patient.add_to(app, /*with_timing=*/true);
  for (const char* name :
       {"--preset", "--frc", "--tidal", "--steps", "--weights", "--levels", "--integrator",
        "--compliance", "--resistance", "--peep", "--breaths-per-min", "--ie"})
    app.get_option(name)->group(breathing);
  app.add_flag("--allow-breathing-changes", c.allow_breathing_changes,
               "Apply BreathingChange messages from lungstream/v1/breathing_control "
               "(default: refuse them; on the control topic they are always refused)")
      ->group(breathing);
  app.add_option("--breathing-change-interval-s", c.breathing_change_interval_s,
                 "Apply at most one breathing change (and republish StreamInfo once) per this "
                 "many seconds (at least 0.1); the newest change wins")
      ->capture_default_str()
      ->group(breathing);
  app.add_option("--breathing", raw.breathing,
                 "What drives the lung: model (the PV timeline), replay:FILE.csv (a recorded "
                 "trace in real time; columns as lungstream-breath --help says) or dds (a sensor "
                 "gateway on lungstream/v1/breath)")
      ->capture_default_str()
      ->group(breathing);
  app.add_flag("--replay-loop", c.replay_loop, "Repeat the replayed trace at its end")
      ->group(breathing);
  app.add_option("--dropout-s", c.dropout_s,
                 "A trace or sensor silent this many seconds hands over to the model, continuing "
                 "the last estimated breathing (0.05 to 60)")
      ->capture_default_str()
      ->group(breathing);
  app.add_option("--predict-ms", c.predict_ms,
                 "With a trace or sensor, frames depict the breathing this many ms after the "
                 "newest sample, extrapolated (0 to 1000)")
      ->capture_default_str()
      ->group(breathing);

  const char* compute = "Deformer";
  app.add_option("--deformer,--backend", raw.deformer, "Deformer: cpu, vulkan or auto")
      ->capture_default_str()
      ->group(compute);
  app.add_option("--gpu", c.gpu, "Vulkan device by name or index (default: the best)")
      ->group(compute);
  app.add_option("--threads", c.threads, "CPU deformer threads (0: all cores)")
      ->capture_default_str()
      ->group(compute);

  const char* stream = "Stream";
  app.add_option("--stream-id", c.stream_id,
                 "Stream id (the DDS key; several streams share a domain)")
      ->capture_default_str()
      ->group(stream);
  app.add_option("--rate-hz", c.rate_hz, "Frames per second")->capture_default_str()->group(stream);
  app.add_option("--keyframe-interval-s", c.keyframe_interval_s,
                 "Seconds between scheduled keyframes (clients may ask for more)")
      ->capture_default_str()
      ->group(stream);
  app.add_option("--frame-history", c.frame_history,
                 fmt::format("Predicted frames kept per stream for reliable readers' repairs, "
                             "1 to {}",
                             proto::kMaxFrameHistory))
      ->capture_default_str()
      ->group(stream);
  app.add_option("--domain", raw.domain, "DDS domain id, 0 to 232 (default: Cyclone's default)")
      ->group(stream);
  app.add_option("--dds-config", c.dds_config,
                 "Cyclone DDS configuration: XML text, file://PATH or PATH "
                 "(default: CYCLONEDDS_URI)")
      ->group(stream);
  app.add_option("--security", c.security_dir,
                 "DDS Security: this server's folder from deploy/security/make-pki.sh "
                 "(refuses to start if it does not validate). Without it the domain is "
                 "unsecured: for loopback and closed test networks only")
      ->group(stream);

  const char* run = "Running";
  app.add_option("--duration-s", c.duration_s,
                 "Stop after this many seconds (0: run until signalled)")
      ->capture_default_str()
      ->group(run);
  app.add_option("--stats-json", c.stats_json, "Write the run's statistics to this file at exit")
      ->group(run);
  app.add_option("--metrics-interval-s", c.metrics_interval_s, "Seconds between metrics log lines")
      ->capture_default_str()
      ->group(run);
  app.add_option("--metrics-port", raw.metrics_port,
                 "Serve Prometheus metrics at http://ADDRESS:PORT/metrics (0: off)")
      ->capture_default_str()
      ->group(run);
  app.add_option("--metrics-address", c.metrics_address,
                 "IPv4 address the metrics endpoint binds (another than loopback exposes "
                 "the metrics to the network and is logged as a warning)")
      ->capture_default_str()
      ->group(run);

  // LUNGSTREAM_<FLAG> for every flag; CLI11 reads it only when the command
  // line did not set the flag.
  for (CLI::Option* option : app.get_options()) {
    const std::vector<std::string>& names = option->get_lnames();
    if (names.empty() || names.front() == "help") continue;
    std::string env = kEnvPrefix + names.front();
    std::transform(env.begin(), env.end(), env.begin(), [](unsigned char ch) {
      return ch == '-' ? '_' : static_cast<char>(std::toupper(ch));
    });
    option->envname(env);
  }
}

bool in_range(double value, double low, double high) {
  return std::isfinite(value) && value >= low && value <= high;
}

// Printable ASCII without spaces: ids appear in logs, metric labels and keys.
bool valid_stream_id(const std::string& id) {
  return !id.empty() && id.size() <= 128 &&
         std::all_of(id.begin(), id.end(), [](unsigned char ch) { return ch > 32 && ch < 127; });
}

Result<std::string> resolve_dds_config(const std::string& text) {
  if (text.empty() || text.front() == '<') return text;
  const std::string prefix = "file://";
  const std::string path = text.starts_with(prefix) ? text.substr(prefix.size()) : text;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return invalid_argument("--dds-config: " + path + ": no such file");
  return prefix + path;
}

Status check_values(const ServerConfig& c, const RawOptions& raw) {
  if (!in_range(c.rate_hz, 1e-3, 1000)) return invalid_argument("--rate-hz must be in (0, 1000]");
  if (!in_range(c.keyframe_interval_s, 1e-3, 86400))
    return invalid_argument("--keyframe-interval-s must be in (0, 86400]");
  if (!in_range(c.step_mm, 1e-6, 1e3)) return invalid_argument("--step-mm must be in [1e-6, 1000]");
  if (!in_range(c.duration_s, 0, 1e9)) return invalid_argument("--duration-s must be 0 or more");
  if (!in_range(c.metrics_interval_s, 1e-3, 86400))
    return invalid_argument("--metrics-interval-s must be in (0, 86400]");
  if (raw.metrics_port < 0 || raw.metrics_port > 65535)
    return invalid_argument("--metrics-port must be 0 to 65535");
  in_addr address{};
  if (inet_pton(AF_INET, c.metrics_address.c_str(), &address) != 1)
    return invalid_argument("--metrics-address: '" + c.metrics_address +
                            "' is not an IPv4 address");
  // The interval is what rate-limits breathing changes: never 0.
  if (!in_range(c.breathing_change_interval_s, 0.1, 86400))
    return invalid_argument("--breathing-change-interval-s must be in [0.1, 86400]");
  if (raw.domain < -1 || raw.domain > 232) return invalid_argument("--domain must be 0 to 232");
  if (!in_range(c.dropout_s, 0.05, 60)) return invalid_argument("--dropout-s must be in [0.05, 60]");
  if (!in_range(c.predict_ms, 0, 1000)) return invalid_argument("--predict-ms must be in [0, 1000]");
  if (!valid_stream_id(c.stream_id))
    return invalid_argument("--stream-id must be 1 to 128 printable characters without spaces");
  if (c.frame_history < 1 || c.frame_history > proto::kMaxFrameHistory)
    return invalid_argument(fmt::format("--frame-history must be 1 to {}", proto::kMaxFrameHistory));
  if (c.threads > 1024) return invalid_argument("--threads must be 0 to 1024");
  return Ok{};
}

Status resolve_breathing_source(const std::string& text, ServerConfig& c) {
  const std::string replay = "replay:";
  if (text == "model") {
    c.breathing_source = BreathingSourceKind::model;
  } else if (text == "dds") {
    c.breathing_source = BreathingSourceKind::dds;
  } else if (text.starts_with(replay) && text.size() > replay.size()) {
    c.breathing_source = BreathingSourceKind::replay;
    c.replay_file = text.substr(replay.size());
  } else {
    return invalid_argument("--breathing: '" + text + "' is not model, replay:FILE.csv or dds");
  }
  return Ok{};
}

bool given(const CLI::App& app, std::string_view flag) {
  const CLI::Option* option = app.get_option_no_throw(std::string(flag));
  return option != nullptr && option->count() > 0;
}

// Preset, then the fit, then the explicit flags, validated together.
Status resolve_patient(const CLI::App& app, const RawOptions& raw, ServerConfig& c) {
  auto patient = raw.patient.build();
  if (!patient) return patient.error();
  c.patient = *patient;
  if (!c.pv_fit.empty()) {
    auto fit = read_pv_fit(c.pv_fit);
    if (!fit) return fit.error();
    // build() applied the explicit flags; the fit fills only the values no
    // flag set.
    apply_pv_fit(
        *fit, [&](std::string_view flag) { return given(app, flag); }, c.patient);
    if (auto status = pv::validate(c.patient); !status)
      return invalid_argument(c.pv_fit + ": " + status.error().message);
  }
  bool one_by_one = !c.pv_fit.empty();
  for (const char* flag : {"--frc", "--tidal", "--steps", "--weights", "--levels", "--integrator",
                           "--compliance", "--resistance", "--peep", "--breaths-per-min", "--ie"})
    one_by_one = one_by_one || given(app, flag);
  c.preset = one_by_one ? "" : app.get_option("--preset")->as<std::string>();
  return Ok{};
}

}  // namespace

std::uint32_t ServerConfig::keyframe_interval_frames() const {
  const double frames = std::round(keyframe_interval_s * rate_hz);
  return frames < 1 ? 1u : frames > 1e9 ? 1'000'000'000u : static_cast<std::uint32_t>(frames);
}

Result<std::optional<ServerConfig>> parse_command_line(std::span<const std::string> args,
                                                       std::ostream& help_out) {
  CLI::App app{
      "lungstream-server: streams a breathing lung mesh over Cyclone DDS.\n"
      "Runs the PV breathing model in real time, deforms the mesh, quantizes and encodes\n"
      "every frame and publishes StreamInfo, keyframes and predicted frames.",
      "lungstream-server"};
  app.footer(kPrecedence);
  app.allow_config_extras(CLI::config_extras_mode::error);
  RawOptions raw;
  add_options(app, raw);

  std::vector<const char*> argv;
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::CallForHelp&) {
    help_out << app.help();
    return std::optional<ServerConfig>{};
  } catch (const CLI::ParseError& e) {
    return invalid_argument(std::string(e.what()) + " (see --help)");
  }
  // The file comes last, so it only fills flags that neither the command
  // line nor the environment set (CLI11 would read it before the environment).
  if (!raw.config_file.empty()) {
    std::ifstream in(raw.config_file);
    if (!in) return invalid_argument("--config: " + raw.config_file + ": cannot open");
    try {
      app.parse_from_stream(in);
    } catch (const CLI::ParseError& e) {
      return invalid_argument(raw.config_file + ": " + e.what());
    }
  }

  ServerConfig c = raw.config;
  if (auto status = check_values(c, raw); !status) return status.error();
  c.use_basis = !raw.no_basis;
  if (auto status = resolve_breathing_source(raw.breathing, c); !status) return status.error();
  if (raw.domain >= 0) c.domain = static_cast<std::uint32_t>(raw.domain);
  c.metrics_port = static_cast<std::uint16_t>(raw.metrics_port);
  auto posture = deform::parse_posture(raw.posture);
  if (!posture) return invalid_argument("--posture: " + posture.error().message);
  c.posture = *posture;
  auto backend = deform::parse_backend(raw.deformer);
  if (!backend) return invalid_argument("--deformer: " + backend.error().message);
  c.deformer = *backend;
  auto dds_config = resolve_dds_config(c.dds_config);
  if (!dds_config) return dds_config.error();
  c.dds_config = *dds_config;
  // DDS Security comes only through --security, whose folder is checked.
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (auto status = c.dds_config.empty()
                        ? dds::refuse_domain_security(uri != nullptr ? uri : "", "CYCLONEDDS_URI")
                        : dds::refuse_domain_security(c.dds_config, "--dds-config");
      !status)
    return status.error();
  if (!c.security_dir.empty())
    if (auto status = dds::check_security_folder(c.security_dir, c.domain); !status)
      return status.error();
  if (auto status = resolve_patient(app, raw, c); !status) return status.error();
  return std::optional<ServerConfig>{std::move(c)};
}

std::string describe(const ServerConfig& c) {
  const pv::Patient& p = c.patient;
  const char* uri = std::getenv("CYCLONEDDS_URI");
  const std::string dds_config = !c.dds_config.empty()
                                     ? (c.dds_config.front() == '<' ? "inline XML" : c.dds_config)
                                 : uri != nullptr ? std::string("CYCLONEDDS_URI=") + uri
                                                  : std::string("Cyclone defaults");
  std::string out = "configuration (flags > LUNGSTREAM_* environment > --config file > defaults):";
  out += fmt::format("\n  model: mesh {}, posture {}, step {} mm, basis {}", c.mesh,
                     deform::posture_name(c.posture), c.step_mm, c.use_basis ? "on" : "off");
  out += fmt::format(
      "\n  breathing: preset {}{}, FRC {} ml, TV {} ml, {} breaths/min, I:E {}:{}, N {}, "
      "weights {}, levels {}; changes by clients {}",
      c.preset.empty() ? "(custom)" : c.preset, c.pv_fit.empty() ? "" : ", fit from " + c.pv_fit,
      p.pv.frc_ml, p.pv.tidal_ml, p.pattern.breaths_per_min, p.pattern.inspiratory_ratio,
      p.pattern.expiratory_ratio, p.pv.steps, fmt::join(p.pv.weights, ","),
      fmt::join(p.pv.levels, ","),
      c.allow_breathing_changes
          ? fmt::format("allowed (at most one per {} s)", c.breathing_change_interval_s)
          : std::string("refused"));
  out += fmt::format("\n  breathing source: {}{}",
                     c.breathing_source == BreathingSourceKind::model ? std::string("model")
                     : c.breathing_source == BreathingSourceKind::dds
                         ? std::string("dds (lungstream/v1/breath)")
                         : "replay " + c.replay_file + (c.replay_loop ? " (looped)" : ""),
                     c.breathing_source == BreathingSourceKind::model
                         ? std::string()
                         : fmt::format(", dropout after {} s, predict {} ms", c.dropout_s,
                                       c.predict_ms));
  out += fmt::format("\n  deformer: {}, gpu {}, threads {}", deform::backend_name(c.deformer),
                     c.gpu.empty() ? "(best)" : c.gpu,
                     c.threads == 0 ? std::string("(all)") : std::to_string(c.threads));
  out += fmt::format(
      "\n  stream: id {}, {} Hz, keyframe every {} s ({} frames), predicted frames reliable, "
      "history {}",
      c.stream_id, c.rate_hz, c.keyframe_interval_s, c.keyframe_interval_frames(), c.frame_history);
  out += fmt::format("\n  dds: domain {}, config {}, security {}",
                     c.domain ? std::to_string(*c.domain) : std::string("(Cyclone default)"),
                     dds_config,
                     c.security_dir.empty() ? "OFF (unsecured: loopback and closed test networks only)"
                                            : c.security_dir);
  out += fmt::format(
      "\n  run: duration {}, stats-json {}, metrics every {} s, http {}",
      c.duration_s > 0 ? fmt::format("{} s", c.duration_s) : std::string("until signalled"),
      c.stats_json.empty() ? "(none)" : c.stats_json, c.metrics_interval_s,
      c.metrics_port == 0 ? std::string("off")
                          : fmt::format("http://{}:{}/metrics", c.metrics_address, c.metrics_port));
  return out;
}

}  // namespace lungstream::server
