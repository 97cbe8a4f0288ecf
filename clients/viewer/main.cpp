// lungstream-view: renders the breathing lung offscreen (PNG), in a window or on an OpenXR headset.
#include <memory>

#include "lungstream/program/program.h"
#include "modes.h"
#include "vulkan_errors.h"

int main(int argc, char** argv) {
  using namespace lungstream;
  auto options = std::make_shared<viewer::ViewOptions>();
  return program::run_program(
      "lungstream-view",
      "lungstream-view: renders a lung mesh, at rest or breathing through the local model, with Vulkan:\n"
      "offscreen to PNG files (--offscreen --out DIR), in a window (--window) or to an OpenXR headset (--xr).\n"
      "Without --mesh it follows a live stream through the client SDK.",
      argc, argv, [options](CLI::App& app) {
        options->add_to(app);
        return std::vector<program::Command>{{&app, [options] {
                                                auto setup = viewer::check(*options);
                                                if (!setup) return program::report(setup.error());
                                                return viewer::run_reporting_device_loss([&] {
                                                  if (options->xr) return viewer::run_xr(*options, *setup);
                                                  if (options->window) return viewer::run_window(*options, *setup);
                                                  return viewer::run_offscreen(*options, *setup);
                                                });
                                              }}};
      });
}
