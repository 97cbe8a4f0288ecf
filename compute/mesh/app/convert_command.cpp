// lungstream-mesh convert: a mesh source written as OBJ, PLY or GLB.
#include <spdlog/spdlog.h>

#include <memory>

#include "commands.h"

namespace lungstream::mesh::cli {
namespace {

struct ConvertOptions {
  SourceOptions source;
  std::string out;
};

int run_convert(const ConvertOptions& options) {
  auto format = format_for_path(options.out);
  if (!format) return report(format.error());
  auto loaded = options.source.open(false);
  if (!loaded) return report(loaded.error());
  if (auto status = write_file(loaded->mesh, options.out, *format); !status) return report(status.error());
  spdlog::info("wrote {}", options.out);
  return kExitOk;
}

}  // namespace

Command add_convert_command(CLI::App& program) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* app = program.add_subcommand("convert", "Write the cleaned mesh as OBJ, PLY or GLB");
  options->source.add_to(*app);
  app->add_option("--out", options->out,
                  "Output file; the extension picks the format: .obj (text, mm), .ply (binary, mm), "
                  ".glb (glTF binary, metres)")
      ->required();
  return {app, [options] { return run_convert(*options); }};
}

}  // namespace lungstream::mesh::cli
