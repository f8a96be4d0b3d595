// Reading measurements from the formats hshfit accepts (CONVENTIONS.md
// section 6) and writing them as CSV. Every importer either returns valid
// Measurements (Measurements::Validate passes) or throws one hsh::Error
// naming the file and the line, row or dataset that is wrong.
//
// - "csv": plain CSV, header with theta_i, phi_i, theta_o, phi_o; every
//   other column is a value channel named by its header, except the optional
//   uncertainties: one column "sigma" (all channels) or one "sigma_<channel>"
//   per channel. Radians, or degrees with ImportOptions::degrees. Polar
//   angles must lie in [0, 90] degrees; azimuths are wrapped into [0, 2 pi).
//   Values may be negative (noise); sigma must be > 0.
// - "ptfe": NIST PTFE CSV (header "lambda,thetai,phi,thetar,phir,f_r11,...",
//   ../shared/data/ptfe-nist/NOTES.md): degrees, phi the incident and phir
//   the outgoing azimuth, a negative polar angle meaning |theta| at azimuth
//   + 180 degrees. One channel per wavelength, named by the wavelength in
//   nanometres ("532nm"), value f_r11; all wavelengths must share the same
//   geometries (matched exactly), which become the samples (file order of the
//   first wavelength).
// - "alta": ALTA .dat text (#DIM nin nout, #PARAM_IN, #PARAM_OUT, optional
//   #VS 0; whitespace-separated rows). Real files often omit #PARAM_OUT
//   (ALTA itself then reads UNKNOWN_OUTPUT and goes on): the values are then
//   what ImportOptions::quantity says (brdf: INV_STERADIAN, brdf_cos:
//   INV_STERADIAN_COSINE_FACTOR), or without it assumed to be the BRDF, with
//   a warning; either way Measurements::source records it. A file without
//   #DIM but with a supported #PARAM_IN takes nin from the parametrisation and
//   nout from the first data row (noted). ImportOptions::quantity also
//   overrides a #PARAM_OUT line (noted). Inputs ISOTROPIC_TL_TV_PROJ_DPHI
//   [theta_l, theta_v cos dphi, theta_v sin dphi] (theta_i = theta_l,
//   phi_i = 0, theta_o = |(a, b)|, phi_o = atan2(b, a)), ISOTROPIC_TV_TL_DPHI,
//   SPHERICAL_TL_PL_TV_PV and RUSIN_TH_TD_PD; outputs INV_STERADIAN (the
//   BRDF) and INV_STERADIAN_COSINE_FACTOR (BRDF cos theta_v, divided by
//   cos theta_v on import). Rows of a cosine-factor file with theta_v within
//   kAltaHorizon of 90 degrees are skipped (the BRDF is undefined there: the
//   stored product is 0 / 0); their number is reported in the notes and in
//   Measurements::source. Rows with theta beyond 90 degrees are an error.
// - "merl": MERL .binary (merl.h).
// - "hdf5": the measurement file (measurement_file.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hshfit/measurements.h"

namespace hshfit {

enum class InputFormat { kAuto, kHdf5, kCsv, kPtfe, kAlta, kMerl };
std::string ToString(InputFormat f);  // "auto" | "hdf5" | "csv" | "ptfe" | "alta" | "merl"
// Throws hsh::Error listing the valid names.
InputFormat InputFormatFromString(const std::string& name);

struct ImportOptions {
  bool degrees = false;  // plain CSV only: angles in degrees
  // What the values are (CONVENTIONS 7, --quantity): for files that do not
  // say (ALTA without #PARAM_OUT, plain CSV, PTFE), or to override what they
  // say (ALTA #PARAM_OUT, the measurement file's quantity attribute; MERL
  // files hold the BRDF and refuse brdf_cos). Unset: the file's own
  // statement, else BRDF. An override that changes the quantity is noted.
  std::optional<Quantity> quantity;
};

// Things an importer did or assumed that the user should hear about (rows
// skipped, an assumed quantity, data that look like the wrong unit), each
// "<path>: <what>". Those that may mean the data are misread start with
// kImportWarning (the CLI prints them as warnings, the others as notes).
using ImportNotes = std::vector<std::string>;
constexpr const char* kImportWarning = "warning: ";

// ALTA cosine-factor rows with theta_v > pi/2 - kAltaHorizon are skipped
// (1 / cos theta_v would exceed 1e6).
constexpr double kAltaHorizon = 1e-6;

Measurements ImportCsv(const std::string& path, const ImportOptions& options = {},
                       ImportNotes* notes = nullptr);
Measurements ImportPtfe(const std::string& path, ImportNotes* notes = nullptr);
Measurements ImportAlta(const std::string& path, ImportNotes* notes = nullptr,
                        const ImportOptions& options = {});

// The format of a file from its contents: HDF5 signature -> hdf5; MERL
// header (int32 90, 90, 180) with the matching size -> merl; a line starting
// with "#DIM" or "#PARAM_IN" among the first lines -> alta; first header line
// starting with "lambda,thetai" (after an optional UTF-8 byte order mark) ->
// ptfe; other text -> csv. Throws hsh::Error saying what the file looks like
// when it is unreadable, a directory, a MERL header with the wrong size, or
// binary (a NUL byte or mostly non-text bytes at the start) without an HDF5
// signature.
InputFormat DetectFormat(const std::string& path);

// Imports `path` as `format` (kAuto: DetectFormat).
Measurements Import(const std::string& path, InputFormat format = InputFormat::kAuto,
                    const ImportOptions& options = {}, ImportNotes* notes = nullptr);

// Writes theta_i, phi_i, theta_o, phi_o (radians), one column per channel
// and, when present, "sigma" ([S]) or "sigma_<channel>" ([S, C]) columns,
// 17 significant digits, atomically. Values are written as stored (see
// Measurements::quantity). ImportCsv reads the file back bit-identically.
void ExportCsv(const std::string& path, const Measurements& m);

}  // namespace hshfit
