// Exports of a fitted model into other tools' formats (CONVENTIONS 8):
//
// - merl: the MERL BRDF table (merl.h) with f at each cell's start angles
//   theta_h = (i / 90)^2 (pi/2), theta_d = j (pi/2) / 90, phi_d = k pi / 180,
//   phi_h = 0 (where MERL's reader's floor index starts the cell). A
//   one-channel model fills R, G and B with the same f; a three-channel model
//   maps its channels to R, G, B in order; other channel counts are refused.
//   Negative f is written as 0 (counted: n_clamped); cells whose start angles
//   put u_i or u_o below the horizon hold no direction pair and are written
//   as 0 (counted: n_below_horizon).
// - c: one self-contained C99 file (libm only) defining
//     void hshfit_model_eval(double theta_i, double phi_i, double theta_o,
//                            double phi_o, double* out);
//   radians (CONVENTIONS 1), out[0..C-1] = f per channel (sr^-1), whatever
//   the fitted target.
// - glsl: the same function in GLSL, in float (GLSL has no double-precision
//   trigonometry), out as `out float result[HSHFIT_C]`; the file has no
//   #version line: include it in a shader of #version 400 or later.
// - csv-grid: f on a regular angle grid, columns theta_i, phi_i, theta_o,
//   phi_o (radians) and one per channel (named as the model's channels).
//   theta_i and theta_o take n_theta + 1 values 0, (pi/2)/n_theta, ..., pi/2;
//   phi_o takes n_phi values 0, 2 pi/n_phi, ...; phi_i is 0 for isotropic
//   families and takes the phi_o values for anisotropic ones.
//
// Every export writes its file atomically (temporary name, then rename) and
// throws hsh::Error naming the output when it cannot.
#pragma once

#include <string>
#include <vector>

#include "hshfit/model.h"

namespace hshfit {

enum class ExportFormat { kMerl, kC, kGlsl, kCsvGrid };
std::string ToString(ExportFormat f);                    // "merl" | "c" | "glsl" | "csv-grid"
ExportFormat ExportFormatFromString(const std::string& name);  // throws hsh::Error
std::vector<ExportFormat> AllExportFormats();

struct ExportOptions {
  int n_theta = 18;  // csv-grid: polar steps over [0, pi/2] (5 degrees)
  int n_phi = 36;    // csv-grid: azimuth steps over [0, 2 pi) (10 degrees)
  // Written into the header comment of c and glsl files (provenance).
  std::string source;
};

struct ExportSummary {
  std::string format, output;
  long long n_values = 0;         // values written (merl: cells x 3; csv-grid: rows x channels)
  long long n_clamped = 0;        // merl: negative values written as 0
  long long n_below_horizon = 0;  // merl: cells (of 90 x 90 x 180) with no direction pair
};

// The C99 and GLSL sources (what `c` and `glsl` write).
std::string ModelSourceC(const Model& model, const std::string& source = "");
std::string ModelSourceGlsl(const Model& model, const std::string& source = "");

// MERL table values, BRDF (sr^-1, before the channel scale), three planes
// R, G, B of merl.h's cell order, and the counts of ExportSummary.
std::vector<double> MerlTable(const Model& model, long long* n_clamped, long long* n_below_horizon);

// Writes the csv-grid file; returns the number of values (rows x channels).
long long WriteCsvGrid(const Model& model, const std::string& path, int n_theta, int n_phi);

ExportSummary ExportModel(const Model& model, ExportFormat format, const std::string& path,
                          const ExportOptions& options = {});

}  // namespace hshfit
