// lungstream-mesh deform: K meshes over one breath, and their volumes.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "commands.h"
#include "lungstream/deform/deform.h"
#include "lungstream/vulkan/vulkan.h"
#include "lungstream/pv/pv.h"
#include "lungstream/pv/patient_options.h"

namespace lungstream::mesh::cli {
namespace {
namespace fs = std::filesystem;

struct DeformOptions {
  SourceOptions source;
  pv::cli::PatientOptions patient;
  int frames = 30;
  std::string out;
  std::string posture = "upright";
  std::string backend = "auto";
  std::string gpu;
  unsigned threads = 0;
  double diaphragm_mm_per_litre = deform::FieldParameters{}.diaphragm_mm_per_litre;
};

int run_deform(const DeformOptions& options) {
  if (options.frames < 1 || options.frames > 100000) return report(invalid_argument("--frames must be 1 to 100000"));
  auto patient = options.patient.build();
  if (!patient) return report(patient.error());
  auto timeline = pv::BreathingTimeline::create(*patient);
  if (!timeline) return report(timeline.error());
  auto posture = deform::parse_posture(options.posture);
  if (!posture) return report(posture.error());
  auto backend = deform::parse_backend(options.backend);
  if (!backend) return report(backend.error());

  auto loaded = options.source.open(true);
  if (!loaded) return report(loaded.error());
  deform::FieldParameters parameters;
  parameters.posture = *posture;
  parameters.diaphragm_mm_per_litre = options.diaphragm_mm_per_litre;
  parameters.threads = options.threads;
  auto built = deform::build_model(loaded->mesh, parameters);
  if (!built) return report(Error{built.error().code, options.source.source + ": " + built.error().message});
  auto model = std::make_shared<const deform::DeformationModel>(std::move(built).value());
  const deform::FieldReport& fr = model->report;
  spdlog::info("field: {} rounds of force sharing (last change {:.2g}), posture {}, diaphragm {} "
               "({:.1f} mm per litre, gain {:.3g}, {:.0f}% of the volume), mediastinum {}",
               fr.iterations, fr.last_change, deform::posture_name(*posture),
               fr.calibrated ? "calibrated" : "not calibrated", fr.dome_mm_per_litre, fr.diaphragm_gain, 100 * fr.diaphragm_share,
               fr.mediastinum_found ? "found" : "not found (one side only: no medial attenuation)");
  auto deformer = vulkan::make_deformer(model, {*backend, options.threads, options.gpu, {}});
  if (!deformer) return report(deformer.error());

  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) return report(io_error(options.out + ": cannot create the folder"));
  std::ofstream csv(fs::path(options.out) / "volumes.csv");
  if (!csv) return report(io_error(options.out + "/volumes.csv: cannot open for writing"));
  csv << "frame,phase,target_ml,mesh_ml\n";

  const int digits = std::max(4, int(std::to_string(options.frames - 1).size()));
  const double period = patient->pattern.period_s(), frc = patient->pv.frc_ml;
  Mesh frame;
  frame.indices = model->indices;
  frame.positions.resize(model->base.size());
  double worst = 0;
  for (int k = 0; k < options.frames; ++k) {
    const pv::BreathingSample sample = timeline->sample(period * k / options.frames);
    auto s = model->scalar_for_breath(sample.volume_ml, frc);
    if (!s) return report(s.error());
    (*deformer)->deform(*s, frame.positions);
    const double target = model->rest_volume_ml * sample.volume_ml / frc;
    const double measured = volume_ml(frame);
    worst = std::max(worst, std::abs(measured - target) / target);
    const fs::path path = fs::path(options.out) / fmt::format("frame_{:0{}d}.ply", k, digits);
    if (auto status = write_file(frame, path, FileFormat::ply); !status) return report(status.error());
    // phase: 0 inhalation, 1 exhalation, as in lungstream-pv's CSVs.
    csv << fmt::format("{},{},{:.6f},{:.6f}\n", k, sample.phase == pv::Phase::inhale ? 0 : 1, target, measured);
  }
  csv.flush();
  if (!csv) return report(io_error(options.out + "/volumes.csv: write failed"));
  spdlog::info("wrote {} frames and volumes.csv to {}: rest {:.1f} ml stands for FRC {:.0f} ml; "
               "largest volume error {:.2e} of target",
               options.frames, options.out, model->rest_volume_ml, frc, worst);
  return kExitOk;
}

}  // namespace

Command add_deform_command(CLI::App& program) {
  auto options = std::make_shared<DeformOptions>();
  CLI::App* app = program.add_subcommand(
      "deform", "K meshes over one breath as PLY (frame_0000.ply, ...) plus volumes.csv");
  options->source.add_to(*app);
  app->add_option("--frames", options->frames, "Meshes over one breath (K)")->capture_default_str();
  app->add_option("--out", options->out, "Output folder (created if missing)")->required();
  app->add_option("--posture", options->posture,
                  "Gravity axis: upright, supine, prone, left-lateral, right-lateral")
      ->capture_default_str();
  app->add_option("--diaphragm-mm-per-l", options->diaphragm_mm_per_litre,
                  "Inferior motion of the diaphragm dome per litre inspired (0: no calibration)")
      ->capture_default_str();
  app->add_option("--backend,--deformer", options->backend, "Deformer: cpu, vulkan or auto")
      ->capture_default_str();
  app->add_option("--gpu", options->gpu, "Vulkan device by name or index (default: the best)");
  app->add_option("--threads", options->threads, "CPU threads (0: all cores)")->capture_default_str();
  options->patient.add_to(*app);
  return {app, [options] { return run_deform(*options); }};
}

}  // namespace lungstream::mesh::cli
