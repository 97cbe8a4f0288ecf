#include "view_options.h"

#include <charconv>

#include "lungstream/sdk/registration.h"
#include "registration_view.h"
#include "transform_file.h"

namespace lungstream::viewer {
namespace {

bool parse_int(std::string_view text, int& out) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  return error == std::errc() && end == text.data() + text.size();
}

// "FRAME:WxH", FRAME 1 or more (frame 0 opens the window), W and H 16 to 8192.
Result<WindowResize> parse_resize(std::string_view text) {
  const auto colon = text.find(':'), by = text.find('x');
  WindowResize r;
  if (colon == std::string_view::npos || by == std::string_view::npos || by < colon ||
      !parse_int(text.substr(0, colon), r.frame) || !parse_int(text.substr(colon + 1, by - colon - 1), r.width) ||
      !parse_int(text.substr(by + 1), r.height))
    return invalid_argument("--resize-at: '" + std::string(text) + "' is not FRAME:WxH (e.g. 5:320x200)");
  if (r.frame < 1 || r.width < 16 || r.width > 8192 || r.height < 16 || r.height > 8192)
    return invalid_argument("--resize-at: FRAME must be 1 or more, W and H 16 to 8192 pixels");
  return r;
}

Error from_sdk(const sdk::Error& e) {
  return e.code == sdk::ErrorCode::io ? io_error(e.message) : parse_error(e.message);
}

// --registration and --fiducials: files read once, before anything is shown.
Status read_placement(const ViewOptions& o, ViewSetup& setup) {
  if (!o.registration.empty()) {
    auto t = register_cli::read_transform_json(o.registration);
    if (!t) return t.error();
    setup.world_from_model = world_from_model(*t);
  }
  if (!o.fiducials.empty()) {
    sdk::Result<sdk::FiducialTable> table = sdk::read_fiducials_csv(o.fiducials);
    if (!table) return from_sdk(table.error());
    for (const sdk::Fiducial& f : table->fiducials) setup.fiducials_mm.push_back(f.position_mm);
  }
  return Ok{};
}

}  // namespace

void ViewOptions::add_to(CLI::App& app) {
  app.add_option("--mesh", mesh, "builtin, builtin:VERTICES or a mesh file, as lungstream-mesh reads it "
                                 "(without it: a live stream through the client SDK)");
  app.add_option("--stream-id", stream_id, "Live stream to follow (default: the first that appears)");
  app.add_option("--domain", domain, "DDS domain of the stream (0-232)")->capture_default_str();
  app.add_option("--dds-config", dds_config, "Cyclone DDS configuration: XML text or file://PATH");
  app.add_option("--wait-s", wait_s, "Live stream: how long to wait for a frame before giving up, s")
      ->capture_default_str();
  app.add_flag("--breathe", breathe, "Breathe through the local model (PV timeline and CPU deformer); else at rest");
  app.add_option("--threads", threads, "CPU deformer threads (0: all cores)")->capture_default_str();
  app.add_flag("--offscreen", offscreen, "Render to PNG files in --out");
  app.add_flag("--window", window, "Show the lung in a desktop window (GLFW): drag to orbit, C colour, E eye, Q quit");
  app.add_option("--screenshot", screenshot, "Window: write the last presented image as PNG (read back from the swapchain)");
  app.add_option("--resize-at", resize_at,
                 "FRAME:WxH: the window resizes itself to WxH pixels before frame FRAME (as a user dragging its "
                 "border would; a new swapchain follows)");
  app.add_flag("--xr", xr, "Render to an OpenXR headset (needs an OpenXR runtime)");
  app.add_option("--out", out, "Folder for frame-SEQ-EYE.png (created if missing)");
  app.add_option("--frames", frames, "Frames to show (default: 1 offscreen; a window runs until closed)");
  app.add_option("--every-s", every_s, "Model time between frames, s")->capture_default_str();
  app.add_option("--start-s", start_s, "Model time of the first frame, s")->capture_default_str();
  app.add_flag("--mask", mask, "Also write frame-SEQ-EYE-mask.png: white where the lung covers the pixel");
  app.add_option("--stats-json", stats_json, "At exit: frames_rendered, render_ms, sample_ms, depicts_to_submit_ms");
  app.add_option("--view-matrix", view_matrix,
                 "m00,m01,...,m33: world mm to the head, row-major, the eye looking down -Z with +Y up "
                 "(default: from the patient's front, framing the mesh)");
  app.add_option("--fov-deg", fov_deg, "L,R,U,D: the asymmetric field of view in degrees (left and down negative; "
                                       "default 30 up and down, the width's share across)");
  app.add_option("--near-mm", near_mm, "Near plane, mm")->capture_default_str();
  app.add_option("--far-mm", far_mm, "Far plane, mm")->capture_default_str();
  app.add_option("--width", width, "Image width per eye, pixels")->capture_default_str();
  app.add_option("--height", height, "Image height per eye, pixels")->capture_default_str();
  app.add_option("--eye", eye, "mono, left, right or both")->capture_default_str();
  app.add_option("--ipd-mm", ipd_mm, "Distance between the eyes, mm")->capture_default_str();
  app.add_option("--colour", colour, "solid, phase or displacement")->capture_default_str();
  app.add_option("--displacement-max-mm", displacement_max_mm, "Displacement at the top of the colour map, mm")
      ->capture_default_str();
  app.add_option("--alpha", alpha, "Opacity of the lung (below 1: translucent)")->capture_default_str();
  app.add_option("--fiducials", fiducials,
                 "With --mesh: FILE.csv (name,x_mm,y_mm,z_mm) of fiducials drawn as markers "
                 "(a stream brings its own)");
  app.add_option("--registration", registration,
                 "FILE.json from `lungstream-register fiducials --json`: the model drawn at model_to_world");
  app.add_option("--marker-mm", marker_mm, "Size of a fiducial marker (centre to tip), mm")->capture_default_str();
  patient.add_to(app);
}

Result<ViewSetup> check(const ViewOptions& o) {
  ViewSetup setup;
  if (o.domain > 232) return invalid_argument("--domain must be 0 to 232");
  if (!(o.wait_s > 0 && o.wait_s <= 3600)) return invalid_argument("--wait-s must be in (0, 3600]");
  if (!o.mesh.empty() && !(o.stream_id.empty() && o.dds_config.empty()))
    return invalid_argument("--mesh shows a mesh file with no server: --stream-id and --dds-config are for a live stream");
  if (o.mesh.empty() && o.breathe) return invalid_argument("--breathe needs --mesh (a live stream breathes by itself)");
  if (o.mesh.empty() && !o.fiducials.empty())
    return invalid_argument("--fiducials needs --mesh (a live stream's fiducials come in its StreamInfo)");
  if (!(o.marker_mm > 0 && o.marker_mm <= 100)) return invalid_argument("--marker-mm must be in (0, 100]");
  if (int(o.offscreen) + int(o.window) + int(o.xr) != 1)
    return invalid_argument("choose one of --offscreen, --window and --xr");
  if (!(o.screenshot.empty() && o.resize_at.empty()) && !o.window)
    return invalid_argument("--screenshot and --resize-at are for --window");
  if (o.offscreen && o.out.empty()) return invalid_argument("--offscreen needs --out DIR");
  if (o.frames < 0 || o.frames > 1000000) return invalid_argument("--frames must be 1 to 1000000");
  if (!(o.every_s >= 0) || !(o.start_s >= 0)) return invalid_argument("--every-s and --start-s must be 0 or more");
  if (o.width < 16 || o.width > 8192 || o.height < 16 || o.height > 8192)
    return invalid_argument("--width and --height must be 16 to 8192 pixels");
  if (!(o.near_mm > 0) || !(o.far_mm > o.near_mm) || !std::isfinite(o.far_mm))
    return invalid_argument("--near-mm and --far-mm: need 0 < near < far (finite)");
  if (!(o.ipd_mm >= 0 && o.ipd_mm <= 200)) return invalid_argument("--ipd-mm must be 0 to 200");
  if (!(o.displacement_max_mm > 0) || !std::isfinite(o.displacement_max_mm))
    return invalid_argument("--displacement-max-mm must be a positive number");
  if (!(o.alpha > 0 && o.alpha <= 1)) return invalid_argument("--alpha must be in (0, 1]");
  if (o.eye == "both") setup.eyes = {Eye::left, Eye::right};
  else if (o.eye == "left") setup.eyes = {Eye::left};
  else if (o.eye == "right") setup.eyes = {Eye::right};
  else if (o.eye == "mono") setup.eyes = {Eye::mono};
  else return invalid_argument("--eye: '" + o.eye + "' is not mono, left, right or both");
  auto colour = parse_colour_mode(o.colour);
  if (!colour) return colour.error();
  setup.colour = *colour;
  if (!o.resize_at.empty()) {
    auto resize = parse_resize(o.resize_at);
    if (!resize) return resize.error();
    setup.resize = *resize;
  }
  if (!o.view_matrix.empty()) {
    auto m = parse_view_matrix(o.view_matrix);
    if (!m) return m.error();
    setup.head_from_world = *m;
  }
  if (o.fov_deg.empty()) {
    setup.fov = symmetric_fov(30, o.width, o.height);
  } else {
    auto fov = parse_fov_degrees(o.fov_deg);
    if (!fov) return fov.error();
    setup.fov = *fov;
  }
  if (auto placed = read_placement(o, setup); !placed) return placed.error();
  return setup;
}

}  // namespace lungstream::viewer
