// lungstream-mesh: inspect, convert and deform lung meshes.
#include "commands.h"

int main(int argc, char** argv) {
  using namespace lungstream::mesh::cli;
  return lungstream::program::run_program(
      "lungstream-mesh",
      "lungstream-mesh: lung surface meshes and the deformation model.\n"
      "A SOURCE is builtin[:VERTICES] (the procedural 2400 ml pair of lungs) or a mesh file.",
      argc, argv, [](CLI::App& app) {
        return std::vector<Command>{add_info_command(app), add_convert_command(app),
                                    add_deform_command(app)};
      });
}
