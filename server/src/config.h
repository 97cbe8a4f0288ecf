// lungstream-server's configuration: every flag, where its value came from,
// and the one parse that merges the command line, the environment and a
// config file.
//
// Precedence, highest first: command-line flags, the environment
// (LUNGSTREAM_<FLAG>, e.g. LUNGSTREAM_RATE_HZ for --rate-hz), the file named by
// --config (TOML or INI, keys are the long flag names: `rate-hz = 30`), the
// defaults. A --pv-fit file sits between the preset and any explicit patient
// flag (from any of the three sources).
//
// Contract: parse_command_line never throws and never exits; a bad flag, value
// or file is an Error (invalid_argument: exit 2) whose one-line message names
// the flag or file. It reads the process environment (getenv) and the files
// named by --config and --pv-fit.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <span>
#include <string>

#include "lungstream/codec/codec.h"
#include "lungstream/deform/deform.h"
#include "lungstream/proto/proto.h"
#include "lungstream/pv/pv.h"
#include "lungstream/result.h"

namespace lungstream::server {

inline constexpr const char* kEnvPrefix = "LUNGSTREAM_";

enum class BreathingSourceKind { model, replay, dds };

struct ServerConfig {
  // The model.
  std::string mesh = "builtin:100000";
  deform::Posture posture = deform::Posture::upright;
  double step_mm = codec::kDefaultStepMm;
  bool use_basis = true;
  std::string fiducials_csv;  // --fiducials; empty: the mesh's landmarks
  // The breathing: the preset, the fit and the flags, validated.
  pv::Patient patient;
  std::string preset = "normal";  // empty when any value was set one by one
  std::string pv_fit;             // the --pv-fit file, for the log
  // What drives the lung: the model's timeline, a replayed trace, or a
  // sensor on lungstream/v1/breath.
  BreathingSourceKind breathing_source = BreathingSourceKind::model;
  std::string replay_file;  // with BreathingSourceKind::replay
  bool replay_loop = false;
  double dropout_s = 0.5;   // a live source silent this long hands over to the model
  double predict_ms = 0.0;  // a live source's frames depict this far past the newest sample
  // The deformer.
  deform::Backend deformer = deform::Backend::automatic;
  std::string gpu;
  unsigned threads = 0;
  // The stream.
  std::string stream_id = "lung";
  double rate_hz = 60.0;
  double keyframe_interval_s = 1.0;
  // Predicted frames the frame writer keeps per stream for a reliable reader
  // to have repaired.
  std::int32_t frame_history = proto::kFrameTopic.history_depth;
  bool allow_breathing_changes = false;
  double breathing_change_interval_s = 1.0;  // at most one change applied per interval
  // DDS.
  std::optional<std::uint32_t> domain;  // empty: Cyclone's default domain
  std::string dds_config;               // XML or file://PATH; empty: CYCLONEDDS_URI
  std::string security_dir;             // DDS Security folder; empty: unsecured
  // Running and reporting.
  double duration_s = 0.0;  // 0: until SIGINT or SIGTERM
  std::string stats_json;
  double metrics_interval_s = 5.0;
  std::uint16_t metrics_port = 0;  // 0: no HTTP endpoint
  std::string metrics_address = "127.0.0.1";  // loopback unless asked otherwise
  bool quiet = false;

  // Frames between scheduled keyframes (at least 1).
  std::uint32_t keyframe_interval_frames() const;
};

// Parses args (args[0] is the program name). Returns the configuration, or
// std::nullopt when --help was asked for (the help text went to help_out), or
// an invalid_argument Error naming the problem.
Result<std::optional<ServerConfig>> parse_command_line(std::span<const std::string> args,
                                                       std::ostream& help_out);

// The effective configuration as one multi-line block, for the start-up log.
std::string describe(const ServerConfig& config);

}  // namespace lungstream::server
