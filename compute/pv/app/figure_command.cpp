// lungstream-pv figure: the paper's figures 2a, 2b, 3a and 3b, as CSV and PNG.
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include "commands.h"
#include "curve_plots.h"
#include "lungstream/pv/patient_options.h"

namespace lungstream::pv::cli {
namespace {

struct FigureOptions {
  PatientOptions patient{"paper"};
  std::string which, out = ".";
};

struct Variant {
  std::string tag;    // column suffix, e.g. "l2_0.05"
  std::string label;  // legend, e.g. "L2 = .05"
  Patient patient;
};

// One family of curves that differ in one parameter (figures 2a, 2b and 3a).
Status write_family(const std::string& name, const std::string& title,
                    const std::vector<Variant>& variants, const std::string& out) {
  std::vector<PvCurves> all;
  int longest = 0;
  for (const Variant& v : variants) {
    auto curves = generate_curves(v.patient);
    if (!curves) return Error{curves.error().code, v.label + ": " + curves.error().message};
    spdlog::info("figure {} {}: {} crossings, monotone {}, hysteresis area {:.0f} ml.steps", name,
                 v.label, curves->crossings(),
                 curves->monotone(Phase::inhale) && curves->monotone(Phase::exhale) ? "yes" : "no",
                 curves->hysteresis_area());
    longest = std::max(longest, curves->steps());
    all.push_back(std::move(curves).value());
  }
  Table table;
  table.columns.push_back("step");
  for (const Variant& v : variants) {
    table.columns.push_back("inhale_" + v.tag + "_ml");
    table.columns.push_back("exhale_" + v.tag + "_ml");
  }
  for (int step = 0; step <= longest; ++step) {
    std::vector<double> row{double(step)};
    for (const PvCurves& c : all) {
      const bool inside = step <= c.steps();
      row.push_back(inside ? c.inhale.volume_ml[static_cast<std::size_t>(step)]
                           : std::numeric_limits<double>::quiet_NaN());
      row.push_back(inside ? c.exhale_plotted_ml(step) : std::numeric_limits<double>::quiet_NaN());
    }
    table.rows.push_back(std::move(row));
  }
  Plot plot = volume_plot(title);
  for (std::size_t i = 0; i < all.size(); ++i)
    add_curve_series(plot, all[i], "(" + variants[i].label + ")", int(i) + 1);
  const std::string base = out + "/figure-" + name;
  if (auto status = write_csv(table, base + ".csv"); !status) return status;
  if (auto status = render_png(plot, base + ".png"); !status) return status;
  spdlog::info("wrote {}.csv and {}.png", base, base);
  return Ok{};
}

std::string short_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

Status figure_2a(const Patient& base, const std::string& out) {
  std::vector<Variant> variants;
  for (double l2 : {0.05, 0.1, 0.2}) {
    Patient p = base;
    p.pv.weights = {1.0, l2};
    p.pv.levels = {1.0, 2.0};
    variants.push_back({"l2_" + short_number(l2), "L2 = " + short_number(l2), p});
  }
  return write_family("2a", "PV relation (L1 = 1, L2 = .05, .1 or .2)", variants, out);
}

Status figure_2b(const Patient& base, const std::string& out) {
  std::vector<Variant> variants;
  for (double divisor : {1.0, 3.0, 4.0, 2.0}) {
    Patient p = base;
    p.pv.weights = {1.0, 0.1};
    p.pv.levels = {1.0, divisor};
    variants.push_back({"d2_" + short_number(divisor), "i = " + short_number(divisor), p});
  }
  return write_family("2b", "PV relation (L1 = 1, L2 = .1, second divisor i = 1, 3, 4 or 2)",
                      variants, out);
}

Status figure_3a(const Patient& base, const std::string& out) {
  std::vector<Variant> variants;
  for (int n : {189, 199}) {
    Patient p = base;
    p.pv.steps = n;
    variants.push_back({"n_" + std::to_string(n), "N = " + std::to_string(n), p});
  }
  return write_family("3a", "PV relation (N = 189 and 199)", variants, out);
}

// Figure 3b: damping D/M over one whole breath, inhalation then exhalation.
Status figure_3b(const Patient& patient, const std::string& out) {
  const PvParameters& pv = patient.pv;
  const auto inhale = damping_profile(pv, Phase::inhale);
  const auto exhale = damping_profile(pv, Phase::exhale);
  const int n = pv.steps;
  Table table;
  table.columns = {"breath_step", "inhale_damping", "exhale_damping"};
  Series in{"Inhalation", {}, {}, "lines lc 1"}, ex{"Exhalation", {}, {}, "lines lc 2"};
  for (int step = 0; step <= 2 * n; ++step) {
    const double d_in = step <= n ? inhale[static_cast<std::size_t>(step)]
                                  : std::numeric_limits<double>::quiet_NaN();
    const double d_ex = step >= n ? exhale[static_cast<std::size_t>(step - n)]
                                  : std::numeric_limits<double>::quiet_NaN();
    table.rows.push_back({double(step), d_in, d_ex});
    if (step <= n) in.x.push_back(step), in.y.push_back(d_in);
    if (step >= n) ex.x.push_back(step), ex.y.push_back(d_ex);
  }
  Plot plot{"Damping over one breath (D/M)",
            "Step of the breath (iterations)",
            "Damping D/M",
            {std::move(in), std::move(ex)}};
  const std::string base = out + "/figure-3b";
  if (auto status = write_csv(table, base + ".csv"); !status) return status;
  if (auto status = render_png(plot, base + ".png"); !status) return status;
  spdlog::info("wrote {}.csv and {}.png", base, base);
  return Ok{};
}

int run_figure(const FigureOptions& options) {
  auto patient = options.patient.build();
  if (!patient) return report(patient.error());
  std::error_code ec;
  std::filesystem::create_directories(options.out, ec);
  if (ec) return report(io_error(options.out + ": cannot create folder: " + ec.message()));
  const bool all = options.which == "all";
  for (const auto& [name, draw] : std::initializer_list<
           std::pair<const char*, Status (*)(const Patient&, const std::string&)>>{
           {"2a", figure_2a}, {"2b", figure_2b}, {"3a", figure_3a}, {"3b", figure_3b}}) {
    if (!all && options.which != name) continue;
    if (auto status = draw(*patient, options.out); !status) return report(status.error());
  }
  return kExitOk;
}

}  // namespace

Command add_figure_command(CLI::App& program) {
  auto options = std::make_shared<FigureOptions>();
  CLI::App* app = program.add_subcommand(
      "figure", "Rebuild a figure of the paper (2a, 2b, 3a, 3b, or all) as CSV and PNG");
  app->add_option("which", options->which, "2a, 2b, 3a, 3b or all")
      ->required()
      ->check(CLI::IsMember({"2a", "2b", "3a", "3b", "all"}));
  app->add_option("--out", options->out, "Folder for figure-<name>.csv and .png")
      ->capture_default_str();
  options->patient.add_to(*app, false);
  return {app, [options] { return run_figure(*options); }};
}

}  // namespace lungstream::pv::cli
