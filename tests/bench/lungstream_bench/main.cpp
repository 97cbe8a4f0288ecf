// lungstream-bench: measurements of the modules, as tables or JSON.
#include "commands.h"

int main(int argc, char** argv) {
  using namespace lungstream::bench;
  return lungstream::program::run_program(
      "lungstream-bench",
      "lungstream-bench: measurements of lungstream's modules (tables, or --json).", argc, argv,
      [](CLI::App& app) {
        return std::vector<Command>{add_codec_command(app), add_deform_command(app),
                                    add_stream_command(app),
                                    add_present_command(app)};
      });
}
