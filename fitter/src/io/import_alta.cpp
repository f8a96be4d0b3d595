// ALTA .dat text import (importers.h).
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

void CheckHeader(const std::string& where, const AltaHeader& h) {
  if (h.nin < 0) FailAt(where, "data before the #DIM header line");
  if (h.input.empty()) FailAt(where, "data before the #PARAM_IN header line");
  if (h.output.empty()) FailAt(where, "data before the #PARAM_OUT header line");
  const AltaInput* in = nullptr;
  for (const auto& k : kInputs)
    if (h.input == k.name) in = &k;
  if (!in) FailAt(where, "#PARAM_IN " + h.input + " is not supported (supported: " + Supported() + ")");
  if (in->dim != h.nin)
    FailAt(where, "#DIM gives " + std::to_string(h.nin) + " inputs but " + h.input + " has " +
                      std::to_string(in->dim));
  if (h.output != "INV_STERADIAN" && h.output != "INV_STERADIAN_COSINE_FACTOR")
    FailAt(where, "#PARAM_OUT " + h.output +
                      " is not supported (supported: INV_STERADIAN, INV_STERADIAN_COSINE_FACTOR)");
}

// Direction pair of one row's inputs (radians).
void ToPair(const std::string& where, const std::string& input, const double* v,
            hsh::Direction* in, hsh::Direction* out) {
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
  in->phi = internal::WrapPhi(pi);
  out->theta = internal::CheckPolar(where, "theta_v", to, false);
  out->phi = internal::WrapPhi(po);
}

std::vector<std::string> ChannelNames(int nout) {
  if (nout == 1) return {"value"};
  if (nout == 3) return {"R", "G", "B"};
  std::vector<std::string> names;
  for (int c = 0; c < nout; ++c) names.push_back("c" + std::to_string(c));
  return names;
}

}  // namespace

Measurements ImportAlta(const std::string& path, ImportNotes* notes) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw hsh::Error(path + ": cannot open for reading");
  AltaHeader h;
  bool header_checked = false;
  std::vector<hsh::Direction> in, out;
  std::vector<double> values;
  long long skipped = 0;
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
    if (!header_checked) {
      CheckHeader(where, h);
      header_checked = true;
    }
    v.clear();
    const char* p = line.c_str() + b;
    while (*p) {
      char* end = nullptr;
      const double x = std::strtod(p, &end);
      if (end == p || (*end && !std::isspace(static_cast<unsigned char>(*end)))) {
        std::string field(p, std::strcspn(p, " \t\r"));
        FailAt(where, "field " + std::to_string(v.size() + 1) + ": '" + field + "' is not a number");
      }
      internal::CheckFinite(where, "field " + std::to_string(v.size() + 1), x);
      v.push_back(x);
      p = end;
      while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
    }
    if (static_cast<int>(v.size()) != h.nin + h.nout)
      FailAt(where, std::to_string(v.size()) + " fields, #DIM " + std::to_string(h.nin) + " " +
                        std::to_string(h.nout) + " needs " + std::to_string(h.nin + h.nout));
    hsh::Direction a, o;
    ToPair(where, h.input, v.data(), &a, &o);
    double scale = 1.0;
    if (h.output == "INV_STERADIAN_COSINE_FACTOR") {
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
    if (h.nin < 0) throw hsh::Error(path + ": not an ALTA file (no #DIM header) or empty");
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
  m.source = "ALTA " + path + " (" + h.input + ", " + h.output + ")";
  if (skipped) {
    const std::string note = std::to_string(skipped) +
                             " rows at theta_v = 90 deg skipped (BRDF = value / cos theta_v is "
                             "undefined there)";
    m.source += "; " + note;
    if (notes) notes->push_back(path + ": " + note);
  }
  m.Validate(path);
  return m;
}

}  // namespace hshfit
