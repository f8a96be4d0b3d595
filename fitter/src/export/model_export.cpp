#include "hshfit/model_export.h"

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "hshfit/csv_table.h"
#include "hshfit/merl.h"

namespace hshfit {
namespace {

constexpr internal::EnumName<ExportFormat> kFormatNames[] = {
    {ExportFormat::kMerl, "merl"},
    {ExportFormat::kC, "c"},
    {ExportFormat::kGlsl, "glsl"},
    {ExportFormat::kCsvGrid, "csv-grid"},
};

}  // namespace

std::string ToString(ExportFormat f) { return internal::EnumToString(kFormatNames, f, "export format"); }

ExportFormat ExportFormatFromString(const std::string& name) {
  return internal::EnumFromString(kFormatNames, name, "export format");
}

std::vector<ExportFormat> AllExportFormats() { return internal::AllEnumValues(kFormatNames); }

ExportSummary ExportModel(const Model& model, ExportFormat format, const std::string& path,
                          const ExportOptions& options) {
  ExportSummary s;
  s.format = ToString(format);
  s.output = path;
  switch (format) {
    case ExportFormat::kMerl: {
      const std::vector<double> table = MerlTable(model, &s.n_clamped, &s.n_below_horizon);
      WriteMerlTable(path, table);
      s.n_values = static_cast<long long>(table.size());
      break;
    }
    case ExportFormat::kC:
      WriteFileAtomically(path, ModelSourceC(model, options.source));
      s.n_values = model.n_coefficients() * static_cast<long long>(model.n_channels());
      break;
    case ExportFormat::kGlsl:
      WriteFileAtomically(path, ModelSourceGlsl(model, options.source));
      s.n_values = model.n_coefficients() * static_cast<long long>(model.n_channels());
      break;
    case ExportFormat::kCsvGrid:
      s.n_values = WriteCsvGrid(model, path, options.n_theta, options.n_phi);
      break;
  }
  return s;
}

}  // namespace hshfit
