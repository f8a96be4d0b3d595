#include "hsh/scatmech.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "hsh/error.h"
#include "hsh/zernike.h"

namespace hsh {
namespace {

[[noreturn]] void Fail(const std::string& path, int line, const std::string& what) {
  throw Error(path + ":" + std::to_string(line) + ": " + what);
}

// Fields of one CSV line; false if the line has no content.
bool SplitFields(const std::string& raw, std::vector<std::string>* fields) {
  fields->clear();
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.find_first_not_of(" \t") == std::string::npos) return false;
  std::istringstream is(line);
  std::string f;
  while (std::getline(is, f, ',')) {
    const size_t b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
    fields->push_back(b == std::string::npos ? "" : f.substr(b, e - b + 1));
  }
  return true;
}

bool ParseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// Sample pairs at which the conversion ratio is measured: generic points
// (no symmetry zeros of cos(l dphi) or of the radial polynomials).
DirectionPairs ProbePairs() {
  DirectionPairs x(3);
  x.set(0, {0.37, 0.21}, {0.93, 1.13});
  x.set(1, {1.21, 2.71}, {0.52, 0.33});
  x.set(2, {0.71, 5.02}, {1.38, 4.40});
  return x;
}

}  // namespace

double ScatmechZernike(int n, int m, int l, const Direction& in, const Direction& out) {
  const int lo = std::min(n, m), hi = std::max(n, m);
  HSH_CHECK(0 <= l && l <= lo && (lo - l) % 2 == 0 && (hi - l) % 2 == 0,
            "need 0 <= l <= min(n, m) with n - l, m - l even");
  const double D = (n == 0 || (n == m && l == 0)) ? 4.0 : (n == m || l == 0) ? 2.0 : 1.0;
  const double ri = ZernikeRho(in.theta), ro = ZernikeRho(out.theta);
  const double radial = ZernikeRadial(n, l, ri) * ZernikeRadial(m, l, ro) +
                        ZernikeRadial(m, l, ri) * ZernikeRadial(n, l, ro);
  return std::sqrt((n + 1.0) * (m + 1.0) / D) / (2 * kPi) * radial *
         std::cos(l * (out.phi - in.phi));
}

ZernikeExpansion ParseScatmechZernike(const std::string& text, const std::string& path,
                                      double lambda_um) {
  if (!(lambda_um > 0) || !std::isfinite(lambda_um))
    throw Error(path + ": wavelength must be > 0 micrometres");
  // (n, m, l) in file order -> sum of a * lambda^p.
  std::map<std::tuple<int, int, int>, double> terms;
  std::istringstream is(text);
  std::string raw;
  std::vector<std::string> f;
  int lineno = 0;
  bool content = false;  // a non-blank, non-comment line was seen
  while (std::getline(is, raw)) {
    ++lineno;
    if (!SplitFields(raw, &f) || f[0].rfind("#", 0) == 0) continue;
    double v[8];
    if (f.size() != 8) Fail(path, lineno, std::to_string(f.size()) + " fields, expected 8 (i,j,m,n,k,l,p,a)");
    bool numeric = true;
    for (int c = 0; c < 8; ++c) numeric = numeric && ParseDouble(f[c], &v[c]);
    const bool first = !content;
    content = true;
    if (!numeric) {
      if (first) continue;  // a header line
      Fail(path, lineno, "a field is not a number");
    }
    int k[7];
    for (int c = 0; c < 7; ++c) {
      if (v[c] != std::floor(v[c]) || std::fabs(v[c]) > 1000)
        Fail(path, lineno, "field " + std::to_string(c + 1) + " must be an integer");
      k[c] = static_cast<int>(v[c]);
    }
    if (!std::isfinite(v[7])) Fail(path, lineno, "coefficient is not finite");
    if (k[0] != 1 || k[1] != 1) continue;  // polarised Mueller elements
    const int n = k[2], m = k[3], az1 = k[4], az2 = k[5], p = k[6];
    if (az1 != az2)
      Fail(path, lineno, "unpolarised term with azimuthal orders " + std::to_string(az1) + " != " +
                             std::to_string(az2) + " (anisotropic; only isotropic expansions are supported)");
    const int l = az1;
    if (n < 0 || m < 0 || l < 0 || l > std::min(n, m) || (n - l) % 2 || (m - l) % 2)
      Fail(path, lineno, "orders (" + std::to_string(n) + ", " + std::to_string(m) + ", " +
                             std::to_string(l) + ") name no Zernike function");
    if (std::max(n, m) > kMaxOrder) Fail(path, lineno, "radial order above " + std::to_string(kMaxOrder));
    terms[{n, m, l}] += v[7] * std::pow(lambda_um, p);
  }
  if (terms.empty()) throw Error(path + ": no unpolarised (i = j = 1) coefficient rows");

  ZernikeExpansion e;
  e.lambda_um = lambda_um;
  for (const auto& t : terms)
    e.order = std::max({e.order, std::get<0>(t.first), std::get<1>(t.first)});
  e.basis = MakeBasis(Family::kZernikeIso, e.order);
  e.index = e.basis->index();
  e.coefficients = Eigen::VectorXd::Zero(e.basis->size());
  const DirectionPairs probe = ProbePairs();
  const Eigen::MatrixXd b = e.basis->Evaluate(probe);
  for (const auto& [key, a] : terms) {
    const auto [n, m, l] = key;
    const BasisIndex target{std::min(n, m), l, std::max(n, m), l};
    int j = 0;
    while (!(e.index[j] == target)) ++j;  // present: same family and order
    // S = ratio * B_j: measure the ratio where B_j is largest, check it at
    // the other probes (a failed check means the two definitions differ).
    Eigen::Index best = 0;
    b.col(j).cwiseAbs().maxCoeff(&best);
    const double ratio = ScatmechZernike(n, m, l, probe.in(best), probe.out(best)) / b(best, j);
    for (Eigen::Index s = 0; s < probe.size(); ++s) {
      const double sv = ScatmechZernike(n, m, l, probe.in(s), probe.out(s));
      // 1e-9 relative to the function's size: both sides are evaluated to
      // ~1e-14, far below any real mismatch (which would be O(1)).
      HSH_CHECK(std::fabs(sv - ratio * b(s, j)) <= 1e-9 * (std::fabs(sv) + std::fabs(b(best, j))),
                "SCATMECH term is not proportional to the zernike-iso function");
    }
    e.coefficients[j] += a * ratio;
  }
  return e;
}

ZernikeExpansion ReadScatmechZernike(const std::string& path, double lambda_um) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScatmechZernike(ss.str(), path, lambda_um);
}

Eigen::VectorXd ZernikeExpansion::Evaluate(const DirectionPairs& x) const {
  HSH_CHECK(basis != nullptr, "empty expansion");
  return basis->Evaluate(x) * coefficients;
}

double ZernikeExpansion::Evaluate(const Direction& in, const Direction& out) const {
  DirectionPairs x(1);
  x.set(0, in, out);
  return Evaluate(x)[0];
}

}  // namespace hsh
