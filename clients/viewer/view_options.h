// The options of lungstream-view and their checks, shared by every mode.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera.h"
#include "colour_mode.h"
#include "mesh_buffers.h"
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
  std::string stats_json, screenshot, resize_at;

  std::string view_matrix, fov_deg, eye = "mono", colour = "solid";
  double near_mm = 10, far_mm = 10000, ipd_mm = 63, displacement_max_mm = 10, alpha = 1;
  std::string fiducials, registration;
  double marker_mm = 4;
  int width = 512, height = 512;

  void add_to(CLI::App& app);
};

// --resize-at FRAME:WxH: the window resizes itself before frame `frame`.
struct WindowResize {
  int frame = 0;
  int width = 0, height = 0;
};

// The camera and look the options describe, checked.
struct ViewSetup {
  std::optional<Matrix4> head_from_world;  // none: the default front view of the mesh
  FieldOfView fov;
  std::vector<Eye> eyes;
  ColourMode colour = ColourMode::solid;
  std::optional<WindowResize> resize;
  Matrix4 world_from_model{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // --registration
  std::vector<Point> fiducials_mm;  // --fiducials, model space
};

// Errors: invalid_argument, one line naming the flag and the problem; the
// --registration and --fiducials files' own (io unreadable, parse malformed).
Result<ViewSetup> check(const ViewOptions& options);

}  // namespace lungstream::viewer
