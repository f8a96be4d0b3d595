// hshfit convert INPUT -o OUTPUT [--format auto|hdf5|csv|ptfe|alta|merl] [--quantity brdf|brdf_cos]
//   [--degrees] [--json]
// Imports measurements (CONVENTIONS 6, text inputs) and writes them as a
// measurement file; the output's extension chooses its format: .csv -> CSV
// (radians), .binary -> MERL, anything else -> HDF5. The output is written
// atomically: on any error nothing at OUTPUT changes.
#include <iostream>

#include "cli.h"
#include "cli_data.h"
#include "hsh/error.h"
#include "hshfit/importers.h"
#include "hshfit/measurement_file.h"
#include "hshfit/merl.h"

namespace hshfit::cli {
namespace {

struct ConvertOptions {
  std::string input, output;
  ImportFlags import;
  bool json = false;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int RunConvert(const ConvertOptions& o) {
  RefuseOverwritingInput(o.output, {o.input});
  InputFormat format;
  ImportNotes notes;
  const Measurements m = LoadMeasurements(o.input, o.import, &format, &notes);
  std::string written;
  if (EndsWith(o.output, ".csv")) {
    ExportCsv(o.output, m);
    written = "csv";
  } else if (EndsWith(o.output, ".binary")) {
    WriteMerl(o.output, m);
    written = "merl";
  } else {
    WriteMeasurements(o.output, m);
    written = "hdf5";
  }
  std::string list;
  for (const auto& c : m.channels) list += (list.empty() ? "" : ", ") + c;
  nlohmann::json j = {{"n_samples", m.size()},     {"channels", m.channels},
                      {"input_format", ToString(format)}, {"output", o.output},
                      {"output_format", written},  {"quantity", ToString(m.quantity)},
                      {"notes", notes}};
  Emit(o.json, j,
       o.input + " (" + ToString(format) + "): " + std::to_string(m.size()) + " samples x " +
           std::to_string(m.n_channels()) + " channels (" + list + ") -> " + o.output + "\n");
  return 0;
}

}  // namespace

void RegisterConvert(CLI::App& app, Runner* run) {
  auto o = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert", "import CSV / PTFE / ALTA / MERL measurements");
  sub->add_option("input", o->input, "input file")->required();
  sub->add_option("-o,--output", o->output, "output: .h5 (HDF5), .csv or .binary (MERL)")->required();
  AddImportFlags(sub, &o->import);
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunConvert(*o); }; });
}

}  // namespace hshfit::cli
