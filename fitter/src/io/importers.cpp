// Format names, detection and the Import dispatcher (importers.h).
#include "hshfit/importers.h"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "hshfit/merl.h"
#include "internal/import_util.h"

namespace hshfit {
namespace {

struct FormatName {
  InputFormat format;
  const char* name;
};
constexpr FormatName kFormats[] = {
    {InputFormat::kAuto, "auto"}, {InputFormat::kHdf5, "hdf5"}, {InputFormat::kCsv, "csv"},
    {InputFormat::kPtfe, "ptfe"}, {InputFormat::kAlta, "alta"}, {InputFormat::kMerl, "merl"},
};

// How far into a text file detection looks for "#DIM".
constexpr int kDetectLines = 200;
// How many leading bytes decide whether a file is text.
constexpr size_t kSniffBytes = 4096;
// A file is binary when its first bytes hold a NUL or more than this
// fraction of control bytes other than tab, CR and LF (text in any ASCII-
// compatible encoding, UTF-8 included, has next to none).
constexpr double kBinaryFraction = 0.05;

bool LooksBinary(const std::string& head) {
  if (head.find('\0') != std::string::npos) return true;
  size_t control = 0;
  for (unsigned char c : head)
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) ++control;
  return control > kBinaryFraction * static_cast<double>(head.size());
}

bool HasMerlHeader(const std::string& head) {
  std::int32_t dims[3] = {0, 0, 0};
  if (head.size() < sizeof dims) return false;
  std::memcpy(dims, head.data(), sizeof dims);
  return dims[0] == kMerlThetaH && dims[1] == kMerlThetaD && dims[2] == kMerlPhiD;
}

bool EndsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

}  // namespace

std::string ToString(InputFormat f) {
  for (const auto& k : kFormats)
    if (k.format == f) return k.name;
  throw hsh::PreconditionError("unknown input format");
}

InputFormat InputFormatFromString(const std::string& name) {
  std::string valid;
  for (const auto& k : kFormats) {
    if (name == k.name) return k.format;
    valid += (valid.empty() ? "" : ", ") + std::string(k.name);
  }
  throw hsh::Error("unknown input format '" + name + "' (valid: " + valid + ")");
}

InputFormat DetectFormat(const std::string& path) {
  std::ifstream f = internal::OpenForReading(path);
  if (IsHdf5File(path)) return InputFormat::kHdf5;
  std::string head(kSniffBytes, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(f.gcount()));
  f.clear();
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  if (HasMerlHeader(head)) {
    const std::streamoff expected = 3 * sizeof(std::int32_t) + 3 * sizeof(double) * kMerlCells;
    if (size == expected) return InputFormat::kMerl;
    throw hsh::Error(path + ": starts with a MERL header (90 x 90 x 180) but has " + std::to_string(size) +
                     " bytes, a MERL file has " + std::to_string(expected) + " (truncated?)");
  }
  if (LooksBinary(head)) {
    const bool named_hdf5 = EndsWith(path, ".h5") || EndsWith(path, ".hdf5");
    throw hsh::Error(path + ": binary data, but no HDF5 signature and no MERL header" +
                     std::string(named_hdf5 ? " (named like an HDF5 file: truncated, damaged or not HDF5)" : "") +
                     "; readable formats: HDF5 measurement files, MERL .binary, CSV, NIST PTFE and ALTA text");
  }
  f.clear();
  f.seekg(0);
  std::string line;
  bool first_content = true;
  for (int k = 0; k < kDetectLines && std::getline(f, line); ++k) {
    if (k == 0 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 byte order mark
    const size_t b = line.find_first_not_of(" \t\r\"");
    if (b == std::string::npos) continue;
    if (line.compare(b, 4, "#DIM") == 0 || line.compare(b, 9, "#PARAM_IN") == 0) return InputFormat::kAlta;
    if (line[b] == '#') continue;
    if (first_content && line.compare(b, 13, "lambda,thetai") == 0) return InputFormat::kPtfe;
    first_content = false;
  }
  return InputFormat::kCsv;
}

Measurements Import(const std::string& path, InputFormat format, const ImportOptions& options,
                    ImportNotes* notes) {
  if (format == InputFormat::kAuto) format = DetectFormat(path);
  Measurements m;
  bool states_quantity = false;  // the file says what its values are
  switch (format) {
    case InputFormat::kHdf5:
      m = ReadMeasurements(path);
      states_quantity = true;
      break;
    case InputFormat::kCsv:
      m = ImportCsv(path, options, notes);
      break;
    case InputFormat::kPtfe:
      m = ImportPtfe(path, notes);
      break;
    case InputFormat::kAlta:
      return ImportAlta(path, notes, options);  // applies options.quantity itself
    case InputFormat::kMerl:
      if (options.quantity == Quantity::kBrdfCos)
        throw hsh::Error(path + ": a MERL file holds BRDF values; quantity brdf_cos does not apply");
      return ReadMerl(path);
    case InputFormat::kAuto:
      throw hsh::PreconditionError("unknown input format");
  }
  if (options.quantity && *options.quantity != m.quantity) {
    const std::string what = "values read as " + ToString(*options.quantity) + " as given";
    if (states_quantity) {
      const std::string note = what + " (the file says " + ToString(m.quantity) + ")";
      if (notes) notes->push_back(path + ": " + note);
      m.source += (m.source.empty() ? "" : "; ") + note;
    } else {
      m.source += (m.source.empty() ? "" : "; ") + what;
    }
    m.quantity = *options.quantity;
  }
  return m;
}

}  // namespace hshfit
