// hshfit export MODEL --format merl|c|glsl|csv-grid -o OUT [--grid-theta N]
//   [--grid-phi M] [--json]
// A model file in another tool's format (CONVENTIONS 8, model_export.h).
// The output is written atomically: on failure nothing is left at OUT.
#include <sstream>

#include "cli.h"
#include "hshfit/model_export.h"
#include "hshfit/model_file.h"

namespace hshfit::cli {
namespace {

struct ExportCliOptions {
  std::string model, output, format;
  int grid_theta = ExportOptions{}.n_theta, grid_phi = ExportOptions{}.n_phi;
  bool json = false;
};

int RunExport(const ExportCliOptions& o) {
  const ExportFormat format = ExportFormatFromString(o.format);
  const Model model = ReadModel(o.model);
  ExportOptions options;
  options.n_theta = o.grid_theta;
  options.n_phi = o.grid_phi;
  options.source = o.model + " (" + CommandLine() + ")";
  const ExportSummary s = ExportModel(model, format, o.output, options);
  nlohmann::json j = {{"format", s.format}, {"output", s.output}, {"n_values", s.n_values},
                      {"n_coefficients", model.n_coefficients()}, {"n_channels", model.n_channels()}};
  std::ostringstream human;
  human << o.model << " -> " << s.output << " (" << s.format << ", " << s.n_values << " values)\n";
  if (format == ExportFormat::kMerl) {
    j["n_clamped"] = s.n_clamped;
    j["n_below_horizon"] = s.n_below_horizon;
    if (model.n_channels() == 1) j["note"] = "one channel written to R, G and B";
    human << "  " << s.n_clamped << " negative values written as 0; " << s.n_below_horizon
          << " cells below the horizon written as 0\n";
  }
  Emit(o.json, j, human.str());
  return 0;
}

}  // namespace

void RegisterExport(CLI::App& app, Runner* run) {
  auto o = std::make_shared<ExportCliOptions>();
  auto* sub = app.add_subcommand("export", "write a model in another tool's format (merl, c, glsl, csv-grid)");
  sub->add_option("model", o->model, "model file (HDF5)")->required();
  std::vector<std::string> names;
  for (const auto f : AllExportFormats()) names.push_back(ToString(f));
  sub->add_option("--format", o->format, "output format")->required()->check(CLI::IsMember(names));
  sub->add_option("-o,--output", o->output, "output file")->required();
  sub->add_option("--grid-theta", o->grid_theta, "csv-grid: polar steps over [0, pi/2]")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  sub->add_option("--grid-phi", o->grid_phi, "csv-grid: azimuth steps over [0, 2 pi)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunExport(*o); }; });
}

}  // namespace hshfit::cli
