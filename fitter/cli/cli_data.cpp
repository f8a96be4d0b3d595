#include "cli_data.h"

#include <filesystem>
#include <iostream>

#include "hsh/error.h"

namespace hshfit::cli {

void AddImportFlags(CLI::App* sub, ImportFlags* flags) {
  sub->add_option("--format", flags->format, "input format")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "hdf5", "csv", "ptfe", "alta", "merl"}));
  sub->add_option("--quantity", flags->quantity,
                  "what the input values are, when the file does not say (ALTA without #PARAM_OUT, CSV) or to "
                  "override it: brdf or brdf_cos (BRDF x cos theta_o)")
      ->check(CLI::IsMember({"brdf", "brdf_cos"}));
  sub->add_flag("--degrees", flags->degrees, "plain CSV angles are in degrees");
}

Measurements LoadMeasurements(const std::string& path, const ImportFlags& flags, InputFormat* format,
                              ImportNotes* notes) {
  InputFormat f = InputFormatFromString(flags.format);
  if (f == InputFormat::kAuto) f = DetectFormat(path);
  ImportOptions options;
  options.degrees = flags.degrees;
  if (!flags.quantity.empty()) options.quantity = QuantityFromString(flags.quantity);
  ImportNotes local;
  ImportNotes& n = notes ? *notes : local;
  const size_t first = n.size();
  Measurements m = Import(path, f, options, &n);
  const std::string warning = kImportWarning;
  for (size_t k = first; k < n.size(); ++k) {
    if (n[k].rfind(warning, 0) == 0)
      std::cerr << "hshfit: warning: " << n[k].substr(warning.size()) << "\n";
    else
      std::cerr << "hshfit: note: " << n[k] << "\n";
  }
  if (format) *format = f;
  return m;
}

Measurements SelectChannel(const Measurements& data, const std::string& name, const std::string& path) {
  try {
    return data.Channel(data.ChannelIndex(name));
  } catch (const hsh::PreconditionError&) {
    throw;
  } catch (const hsh::Error& e) {
    throw hsh::Error(path + ": " + e.what());
  }
}

void RefuseOverwritingInput(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  for (const auto& input : inputs) {
    if (input.empty()) continue;
    std::error_code ec;
    // Same device and inode (stat through links): any spelling of the path,
    // hard links and symbolic links all match.
    if (fs::equivalent(output, input, ec) && !ec)
      throw hsh::Error(output + ": is the input file " + input +
                       " (the same file); refusing to overwrite an input (choose another output)");
  }
}

}  // namespace hshfit::cli
