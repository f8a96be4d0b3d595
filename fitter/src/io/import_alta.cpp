// ALTA .dat text import (importers.h).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "hshfit/importers.h"
#include "internal/import_util.h"

namespace hshfit {
namespace {

using internal::FailAt;
using internal::Where;

// The input parametrisations we read, with their dimension.
struct AltaInput {
  const char* name;
  int dim;
};
constexpr AltaInput kInputs[] = {
    {"ISOTROPIC_TL_TV_PROJ_DPHI", 3},  // theta_l, theta_v cos dphi, theta_v sin dphi
    {"ISOTROPIC_TV_TL_DPHI", 3},       // theta_v, theta_l, dphi
    {"SPHERICAL_TL_PL_TV_PV", 4},      // theta_l, phi_l, theta_v, phi_v
    {"RUSIN_TH_TD_PD", 3},             // theta_h, theta_d, phi_d (phi_h = 0)
};

constexpr const char* kBrdfOutput = "INV_STERADIAN";
constexpr const char* kCosineOutput = "INV_STERADIAN_COSINE_FACTOR";

struct AltaHeader {
  int nin = -1, nout = -1;
  std::string input, output;
};

std::string Supported() {
  std::string s;
  for (const auto& in : kInputs) s += (s.empty() ? "" : ", ") + std::string(in.name);
  return s;
}

void ParseDirective(const std::string& where, const std::string& line, AltaHeader* h) {
  std::istringstream is(line.substr(1));
  std::string key;
  is >> key;
  if (key == "DIM") {
    if (!(is >> h->nin >> h->nout) || h->nin < 1 || h->nout < 1 || h->nout > 64)
      FailAt(where, "#DIM needs two positive integers (inputs, outputs <= 64)");
  } else if (key == "PARAM_IN") {
    is >> h->input;
  } else if (key == "PARAM_OUT") {
    is >> h->output;
  } else if (key == "VS") {
    int vs = -1;
    if (!(is >> vs) || vs != 0)
      FailAt(where, "#VS other than 0 (confidence intervals) is not supported");
  }
  // Other lines (#SAMPLE, #ORIGIN, #ALTA HEADER ..., comments) carry no data.
}

const AltaInput* FindInput(const std::string& name) {
  for (const auto& k : kInputs)
    if (name == k.name) return &k;
  return nullptr;
}

// Checks the header at the first data row (`where`, `fields` numbers) and
// fills what the file left out: nin/nout without #DIM from #PARAM_IN and the
// row, the output without #PARAM_OUT (or overridden) from options.quantity.
// Returns what Measurements::source should add ("" if nothing).
std::string CompleteHeader(const std::string& path, const std::string& where, size_t fields,
                           const ImportOptions& options, AltaHeader* h, ImportNotes* notes) {
  std::string source;
  if (h->input.empty()) {
    if (h->nin < 0) FailAt(where, "data before the #DIM and #PARAM_IN header lines (not an ALTA file?)");
    FailAt(where, "data before the #PARAM_IN header line (supported: " + Supported() + ")");
  }
  const AltaInput* in = FindInput(h->input);
  if (!in)
    FailAt(where, "#PARAM_IN " + internal::Excerpt(h->input) + " is not supported (supported: " + Supported() + ")");
  if (h->nin < 0) {
    const long long nout = static_cast<long long>(fields) - in->dim;
    if (nout < 1 || nout > 64)
      FailAt(where, "no #DIM line, and " + std::to_string(fields) + " fields do not give " + h->input + "'s " +
                        std::to_string(in->dim) + " inputs plus 1 to 64 outputs");
    h->nin = in->dim;
    h->nout = static_cast<int>(nout);
    const std::string note = "no #DIM line: " + std::to_string(h->nin) + " inputs (" + h->input + ") and " +
                             std::to_string(h->nout) + " outputs, from the first data row";
    source += "; " + note;
    if (notes) notes->push_back(path + ": " + note);
  }
  if (in->dim != h->nin)
    FailAt(where, "#DIM gives " + std::to_string(h->nin) + " inputs but " + h->input + " has " +
                      std::to_string(in->dim));
  if (!h->output.empty() && h->output != kBrdfOutput && h->output != kCosineOutput)
    FailAt(where, "#PARAM_OUT " + internal::Excerpt(h->output) + " is not supported (supported: " + kBrdfOutput +
                      ", " + kCosineOutput + ")");
  if (options.quantity) {
    const std::string given = *options.quantity == Quantity::kBrdfCos ? kCosineOutput : kBrdfOutput;
    if (h->output.empty()) {
      source += "; no #PARAM_OUT line: values are " + ToString(*options.quantity) + " (" + given + ") as given";
    } else if (h->output != given) {
      const std::string note = "#PARAM_OUT " + h->output + " overridden: values read as " +
                               ToString(*options.quantity) + " (" + given + ") as given";
      source += "; " + note;
      if (notes) notes->push_back(path + ": " + note);
    }
    h->output = given;
  } else if (h->output.empty()) {
    const std::string note = "no #PARAM_OUT line: the values are assumed to be the BRDF (INV_STERADIAN)";
    source += "; " + note;
    internal::Warn(notes, path,
                   note + "; if they are BRDF x cos theta_v, import with quantity brdf_cos (--quantity brdf_cos)");
    h->output = kBrdfOutput;
  }
  return source;
}

// Direction pair of one row's inputs (radians); raises *max_abs_phi to the
// row's largest raw |azimuth|.
void ToPair(const std::string& where, const std::string& input, const double* v,
            hsh::Direction* in, hsh::Direction* out, double* max_abs_phi) {
  double ti, pi = 0, to, po;
  if (input == "ISOTROPIC_TL_TV_PROJ_DPHI") {
    ti = v[0];
    to = std::hypot(v[1], v[2]);
    po = std::atan2(v[2], v[1]);
  } else if (input == "ISOTROPIC_TV_TL_DPHI") {
    to = v[0];
    ti = v[1];
    po = v[2];
  } else if (input == "SPHERICAL_TL_PL_TV_PV") {
    ti = v[0];
    pi = v[1];
    to = v[2];
    po = v[3];
  } else {  // RUSIN_TH_TD_PD
    hsh::HalfDiff hd;
    hd.theta_h = v[0];
    hd.theta_d = v[1];
    hd.phi_d = v[2];
    if (!hsh::FromHalfDiff(hd, in, out))
      FailAt(where, "half/difference angles put a direction below the horizon");
    return;
  }
  in->theta = internal::CheckPolar(where, "theta_l", ti, false);
  *max_abs_phi = std::max({*max_abs_phi, std::fabs(pi), std::fabs(po)});
  in->phi = internal::CheckAzimuth(where, "phi_l", pi, false);
  out->theta = internal::CheckPolar(where, "theta_v", to, false);
  out->phi = internal::CheckAzimuth(where, "phi_v", po, false);
}

std::vector<std::string> ChannelNames(int nout) {
  if (nout == 1) return {"value"};
  if (nout == 3) return {"R", "G", "B"};
  std::vector<std::string> names;
  for (int c = 0; c < nout; ++c) names.push_back("c" + std::to_string(c));
  return names;
}

}  // namespace

Measurements ImportAlta(const std::string& path, ImportNotes* notes, const ImportOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw hsh::Error(path + ": cannot open for reading");
  AltaHeader h;
  bool header_checked = false;
  std::string header_source;  // what CompleteHeader assumed or was told
  std::vector<hsh::Direction> in, out;
  std::vector<double> values;
  long long skipped = 0;
  double max_abs_phi = 0;
  std::string line;
  int lineno = 0;
  std::vector<double> v;
  while (std::getline(file, line)) {
    ++lineno;
    const std::string where = Where(path, lineno);
    size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    if (line[b] == '#') {
      if (header_checked) continue;  // comments after the data starts
      ParseDirective(where, line.substr(b), &h);
      continue;
    }
    if (!header_checked && h.input.empty()) CompleteHeader(path, where, 0, options, &h, notes);  // throws
    v.clear();
    const char* p = line.c_str() + b;
    while (*p) {
      char* end = nullptr;
      const double x = std::strtod(p, &end);
      if (end == p || (*end && !std::isspace(static_cast<unsigned char>(*end)))) {
        std::string field(p, std::strcspn(p, " \t\r"));
        FailAt(where, "field " + std::to_string(v.size() + 1) + ": '" + internal::Excerpt(field) +
                          "' is not a number");
      }
      internal::CheckFinite(where, "field " + std::to_string(v.size() + 1), x);
      v.push_back(x);
      p = end;
      while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    }
    if (!header_checked) {
      header_source = CompleteHeader(path, where, v.size(), options, &h, notes);
      header_checked = true;
    }
    if (static_cast<int>(v.size()) != h.nin + h.nout)
      FailAt(where, std::to_string(v.size()) + " fields, #DIM " + std::to_string(h.nin) + " " +
                        std::to_string(h.nout) + " needs " + std::to_string(h.nin + h.nout));
    hsh::Direction a, o;
    ToPair(where, h.input, v.data(), &a, &o, &max_abs_phi);
    double scale = 1.0;
    if (h.output == kCosineOutput) {
      if (o.theta > hsh::kPi / 2 - kAltaHorizon) {
        ++skipped;
        continue;
      }
      scale = 1.0 / std::cos(o.theta);
    }
    in.push_back(a);
    out.push_back(o);
    for (int c = 0; c < h.nout; ++c) values.push_back(v[h.nin + c] * scale);
  }
  if (file.bad()) throw hsh::Error(path + ": read error");
  if (!header_checked) {
    if (h.nin < 0 && h.input.empty())
      throw hsh::Error(path + ": not an ALTA file (no #DIM or #PARAM_IN header) or empty");
    throw hsh::Error(path + ": no data rows after the header");
  }
  if (in.empty()) throw hsh::Error(path + ": every row is at theta_v = 90 deg (all skipped)");

  Measurements m;
  const Eigen::Index n = static_cast<Eigen::Index>(in.size());
  m.x.resize(n);
  m.value.resize(n, h.nout);
  for (Eigen::Index s = 0; s < n; ++s) {
    m.x.set(s, in[s], out[s]);
    for (int c = 0; c < h.nout; ++c) m.value(s, c) = values[static_cast<size_t>(s) * h.nout + c];
  }
  m.channels = ChannelNames(h.nout);
  m.quantity = Quantity::kBrdf;
  m.source = "ALTA " + path + " (" + h.input + ", " + h.output + ")" + header_source;
  if (skipped) {
    const std::string note = std::to_string(skipped) +
                             " rows at theta_v = 90 deg skipped (BRDF = value / cos theta_v is "
                             "undefined there)";
    m.source += "; " + note;
    if (notes) notes->push_back(path + ": " + note);
  }
  m.Validate(path);
  internal::WarnImplausible(m, path, false, max_abs_phi, notes);
  return m;
}

}  // namespace hshfit
