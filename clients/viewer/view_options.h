// The options of lungstream-view and their checks, shared by every mode.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera.h"
#include "colour_mode.h"
#include "lungstream/pv/patient_options.h"
#include "lungstream/result.h"

namespace lungstream::viewer {

struct ViewOptions {
  std::string mesh;  // empty: a live stream
  std::string stream_id, dds_config;
  std::uint32_t domain = 0;
  double wait_s = 10;
  bool breathe = false;
  pv::cli::PatientOptions patient;
  unsigned threads = 0;

  bool offscreen = false, window = false, xr = false;
  std::string out;
  int frames = 0;  // 0: one offscreen, until closed in a window
  double every_s = 0.5, start_s = 0.0;
  bool mask = false;
  std::string stats_json, screenshot;

  std::string view_matrix, fov_deg, eye = "mono", colour = "solid";
  double near_mm = 10, far_mm = 10000, ipd_mm = 63, displacement_max_mm = 10, alpha = 1;
  int width = 512, height = 512;

  void add_to(CLI::App& app);
};

// The camera and look the options describe, checked.
struct ViewSetup {
  std::optional<Matrix4> head_from_world;  // none: the default front view of the mesh
  FieldOfView fov;
  std::vector<Eye> eyes;
  ColourMode colour = ColourMode::solid;
};

// Error (invalid_argument): one line naming the flag and the problem.
Result<ViewSetup> check(const ViewOptions& options);

}  // namespace lungstream::viewer
