// lungstream-pv: the breathing PV driver from the command line.
#include "commands.h"

int main(int argc, char** argv) {
  using namespace lungstream::pv::cli;
  return lungstream::program::run_program(
      "lungstream-pv",
      "lungstream-pv: the pressure-volume breathing driver (seed paper, eqs. 1-8).\n"
      "Curves over the steps of a breath, the paper's figures, real-time timelines, fits, and\n"
      "measured breathing traces followed breath by breath.",
      argc, argv, [](CLI::App& app) {
        return std::vector<Command>{add_curve_command(app), add_figure_command(app),
                                    add_timeline_command(app), add_fit_command(app),
                                    add_track_command(app)};
      });
}
