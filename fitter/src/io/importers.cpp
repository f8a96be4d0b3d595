// Format names, detection and the Import dispatcher (importers.h).
#include "hshfit/importers.h"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "hshfit/merl.h"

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

bool LooksLikeMerl(std::ifstream& f) {
  std::int32_t dims[3] = {0, 0, 0};
  f.clear();
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  f.seekg(0);
  if (!f.read(reinterpret_cast<char*>(dims), sizeof dims)) return false;
  return dims[0] == kMerlThetaH && dims[1] == kMerlThetaD && dims[2] == kMerlPhiD &&
         size == static_cast<std::streamoff>(sizeof dims + 3 * sizeof(double) * kMerlCells);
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
  std::ifstream f(path, std::ios::binary);
  if (!f) throw hsh::Error(path + ": cannot open for reading");
  if (IsHdf5File(path)) return InputFormat::kHdf5;
  if (LooksLikeMerl(f)) return InputFormat::kMerl;
  f.clear();
  f.seekg(0);
  std::string line;
  bool first_content = true;
  for (int k = 0; k < kDetectLines && std::getline(f, line); ++k) {
    const size_t b = line.find_first_not_of(" \t\r\"");
    if (b == std::string::npos) continue;
    if (line.compare(b, 4, "#DIM") == 0) return InputFormat::kAlta;
    if (line[b] == '#') continue;
    if (first_content && line.compare(b, 13, "lambda,thetai") == 0) return InputFormat::kPtfe;
    first_content = false;
  }
  return InputFormat::kCsv;
}

Measurements Import(const std::string& path, InputFormat format, const ImportOptions& options,
                    ImportNotes* notes) {
  if (format == InputFormat::kAuto) format = DetectFormat(path);
  switch (format) {
    case InputFormat::kHdf5:
      return ReadMeasurements(path);
    case InputFormat::kCsv:
      return ImportCsv(path, options);
    case InputFormat::kPtfe:
      return ImportPtfe(path);
    case InputFormat::kAlta:
      return ImportAlta(path, notes);
    case InputFormat::kMerl:
      return ReadMerl(path);
    case InputFormat::kAuto:
      break;
  }
  throw hsh::PreconditionError("unknown input format");
}

}  // namespace hshfit
