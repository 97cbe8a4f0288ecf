// lungstream-register: registration of the model to the patient from the
// command line (fiducials, then surface refinement), as the SDK does it.
#include "commands.h"

int main(int argc, char** argv) {
  using namespace lungstream::register_cli;
  return lungstream::program::run_program(
      "lungstream-register",
      "lungstream-register: the transform from model space (LPS mm) to the world.\n"
      "fiducials: paired-point fit with FRE and predicted TRE; surface: ICP on a point cloud.",
      argc, argv, [](CLI::App& app) {
        return std::vector<Command>{add_fiducials_command(app), add_surface_command(app)};
      });
}
