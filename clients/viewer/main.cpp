// lungstream-view: renders the breathing lung offscreen (PNG) or on an OpenXR headset.
#include <memory>

#include "lungstream/program/program.h"
#include "modes.h"

int main(int argc, char** argv) {
  using namespace lungstream;
  auto options = std::make_shared<viewer::ViewOptions>();
  return program::run_program(
      "lungstream-view",
      "lungstream-view: renders a lung mesh, at rest or breathing through the local model, with Vulkan:\n"
      "offscreen to PNG files (--offscreen --out DIR) or to an OpenXR headset (--xr).",
      argc, argv, [options](CLI::App& app) {
        options->add_to(app);
        return std::vector<program::Command>{{&app, [options] {
                                                auto setup = viewer::check(*options);
                                                if (!setup) return program::report(setup.error());
                                                return options->xr ? viewer::run_xr(*options, *setup)
                                                                   : viewer::run_offscreen(*options, *setup);
                                              }}};
      });
}
