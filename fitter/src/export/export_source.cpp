// C99 and GLSL sources of a model (model_export.h, CONVENTIONS 8). One body
// serves both languages: it is written against a few macros (HSHFIT_REAL,
// HSHFIT_OUT, ...) that the preamble of each language defines; only the
// coefficient tables and the entry point's signature differ.
//
// The generated evaluator follows libhsh's definitions (CONVENTIONS 2-3):
//   T_n^m(theta) = N_n^m P_n^m(2 cos theta - 1), no Condon-Shortley phase, by
//     the normalised recurrences of legendre.cpp (slot n (n + 1) / 2 + m);
//   Z_n^l(theta) = sqrt((n + 1) / (2 pi)) R_n^l(sqrt(2) sin(theta / 2)), R by
//     Kintner's recurrence (zernike.cpp);
//   single functions S_nm = Y_n^|m| Phi_m (eq. 5; the (-1)^m of m < 0 for HSH
//     only), slot n^2 + n + m;
//   half/difference angles as halfdiff.cpp, from the canonically ordered pair;
// and each term of the model is (slot a, slot b, azimuthal degree, scale):
//   anisotropic:  scale (S_a(u_i) S_b(u_o) + S_b(u_i) S_a(u_o)),
//   isotropic:    scale (Y_a(t_i) Y_b(t_o) + Y_b(t_i) Y_a(t_o)) cos(m dphi),
//   halfdiff-hsh: scale T_a(theta_h) T_b(theta_d) cos(q phi_d),
//   halfdiff-hsh-aniso: S_a(theta_h, phi_h) S_b(theta_d, phi_d),
// with the scales of basis.cpp / halfdiff_basis.cpp. brdf-coscos models are
// divided by max(cos t_i, 1e-6) max(cos t_o, 1e-6) as PredictBrdf does,
// brdf-coscos-soft ones by the soft factor of model.h (TargetFactor).
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "hsh/error.h"
#include "hsh/family.h"
#include "hsh/legendre.h"
#include "hshfit/model_export.h"

namespace hshfit {
namespace {

enum class Language { kC, kGlsl };

enum class Shape { kAnisotropic, kIsotropic, kHalfDiff, kHalfDiffAniso };

Shape ShapeOf(hsh::Family f) {
  switch (f) {
    case hsh::Family::kHelmholtzHsh:
    case hsh::Family::kZernikeAniso:
      return Shape::kAnisotropic;
    case hsh::Family::kIsotropicHsh:
    case hsh::Family::kZernikeIso:
      return Shape::kIsotropic;
    case hsh::Family::kHalfDiffHsh:
      return Shape::kHalfDiff;
    case hsh::Family::kHalfDiffHshAniso:
      return Shape::kHalfDiffAniso;
  }
  throw hsh::PreconditionError("unknown basis family");
}

bool IsZernike(hsh::Family f) {
  return f == hsh::Family::kZernikeIso || f == hsh::Family::kZernikeAniso;
}

int SingleSlot(int n, int m) { return n * n + n + m; }

struct Term {
  int a, b, degree;
  double scale;
};

// The model's terms, in its coefficient order.
std::vector<Term> Terms(const Model& model) {
  model.MakeBasis();  // checks the index against the family
  const Shape shape = ShapeOf(model.family);
  const double sqrt_half = std::sqrt(0.5);
  std::vector<Term> terms;
  for (const auto& b : model.index) {
    Term t{};
    switch (shape) {
      case Shape::kAnisotropic:  // B_ab, a = (n, m) <= b = (p, q)
        t = {SingleSlot(b.n, b.m), SingleSlot(b.p, b.q), 0,
             (b.n == b.p && b.m == b.q) ? 0.5 : sqrt_half};
        break;
      case Shape::kIsotropic:  // (n, m, p, m)
        t = {hsh::LegendreIndex(b.n, b.m), hsh::LegendreIndex(b.p, b.m), b.m,
             (b.m == 0 ? 1.0 : std::sqrt(2.0)) * (b.n == b.p ? 0.5 : sqrt_half)};
        break;
      case Shape::kHalfDiff:  // (n, 0, p, q)
        t = {hsh::LegendreIndex(b.n, 0), hsh::LegendreIndex(b.p, b.q), b.q,
             std::sqrt(2 * hsh::kPi) * (b.q == 0 ? 1.0 : std::sqrt(2.0))};
        break;
      case Shape::kHalfDiffAniso:  // (n, m, p, q)
        t = {SingleSlot(b.n, b.m), SingleSlot(b.p, b.q), 0, 1.0};
        break;
    }
    terms.push_back(t);
  }
  return terms;
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // A float literal in both languages (GLSL would read "1" as int).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// `type name[size] = {...}` in C, `const type name[size] = type[size](...)` in GLSL.
template <typename T, typename Fmt>
std::string Table(Language lang, const char* type, const char* name, const std::vector<T>& v, Fmt fmt) {
  std::ostringstream os;
  const std::string size = std::to_string(v.size());
  if (lang == Language::kC)
    os << "static const " << type << " " << name << "[" << size << "] = {";
  else
    os << "const " << type << " " << name << "[" << size << "] = " << type << "[" << size << "](";
  for (size_t k = 0; k < v.size(); ++k) os << (k % 6 ? " " : "\n  ") << fmt(v[k]) << (k + 1 < v.size() ? "," : "");
  os << (lang == Language::kC ? "\n};\n" : "\n);\n");
  return os.str();
}

const char* kPreambleC = R"(#include <math.h>

#define HSHFIT_REAL double
#define HSHFIT_CAST(x) ((double)(x))
#define HSHFIT_FN static
#define HSHFIT_OUT
#define HSHFIT_IN const
#define HSHFIT_ATAN2(y, x) atan2(y, x)
#define HSHFIT_ABS(x) fabs(x)
)";

const char* kPreambleGlsl = R"(// GLSL (float): include after a #version 400 (or later) line.
#define HSHFIT_REAL float
#define HSHFIT_CAST(x) float(x)
#define HSHFIT_FN
#define HSHFIT_OUT out
#define HSHFIT_IN in
#define HSHFIT_ATAN2(y, x) atan(y, x)
#define HSHFIT_ABS(x) abs(x)
)";

// Polar tables T_n^m (HSH) or Z_n^l (Zernike), slot n (n + 1) / 2 + m.
const char* kLegendre = R"(
/* T_n^m(theta) = N_n^m P_n^m(2 cos theta - 1), N_n^m = sqrt((2n+1)(n-m)!/(2 pi (n+m)!)),
   no Condon-Shortley phase; normalised recurrences; slot n (n + 1) / 2 + m. */
HSHFIT_FN void hshfit_polar(HSHFIT_REAL theta, HSHFIT_OUT HSHFIT_REAL t[HSHFIT_NP]) {
  HSHFIT_REAL c = cos(theta);
  HSHFIT_REAL x = 2.0 * c - 1.0;
  /* sqrt(1 - x^2) = 2 sqrt(2 cos theta) |sin(theta / 2)| */
  HSHFIT_REAL s = 2.0 * sqrt(2.0 * (c > 0.0 ? c : 0.0)) * HSHFIT_ABS(sin(0.5 * theta));
  int n, m, k;
  t[0] = 1.0;
  for (m = 0; m <= HSHFIT_N; ++m) {
    int mm = m * (m + 1) / 2 + m;
    if (m > 0)
      t[mm] = sqrt((2.0 * HSHFIT_CAST(m) + 1.0) / (2.0 * HSHFIT_CAST(m))) * s * t[(m - 1) * m / 2 + m - 1];
    if (m + 1 <= HSHFIT_N) t[(m + 1) * (m + 2) / 2 + m] = sqrt(2.0 * HSHFIT_CAST(m) + 3.0) * x * t[mm];
    for (n = m + 2; n <= HSHFIT_N; ++n) {
      HSHFIT_REAL nn = HSHFIT_CAST(n), mr = HSHFIT_CAST(m);
      HSHFIT_REAL a = sqrt((4.0 * nn * nn - 1.0) / (nn * nn - mr * mr));
      HSHFIT_REAL b = sqrt(((nn - 1.0) * (nn - 1.0) - mr * mr) / (4.0 * (nn - 1.0) * (nn - 1.0) - 1.0));
      t[n * (n + 1) / 2 + m] = a * (x * t[(n - 1) * n / 2 + m] - b * t[(n - 2) * (n - 1) / 2 + m]);
    }
  }
  for (k = 0; k < HSHFIT_NP; ++k) t[k] *= 0.39894228040143267794; /* 1 / sqrt(2 pi) */
}
)";

const char* kZernike = R"(
/* Z_n^l(theta) = sqrt((n + 1) / (2 pi)) R_n^l(rho), rho = sqrt(2) sin(theta / 2), R by
   Kintner's recurrence; slot n (n + 1) / 2 + l (n - l odd: 0). */
HSHFIT_FN void hshfit_polar(HSHFIT_REAL theta, HSHFIT_OUT HSHFIT_REAL t[HSHFIT_NP]) {
  HSHFIT_REAL rho = 1.4142135623730950488 * sin(0.5 * theta);
  HSHFIT_REAL rho2 = rho * rho, rho_l = 1.0;
  int n, l, k;
  for (k = 0; k < HSHFIT_NP; ++k) t[k] = 0.0;
  for (l = 0; l <= HSHFIT_N; ++l) {
    HSHFIT_REAL lr = HSHFIT_CAST(l);
    if (l > 0) rho_l *= rho;
    t[l * (l + 1) / 2 + l] = rho_l;
    if (l + 2 <= HSHFIT_N) t[(l + 2) * (l + 3) / 2 + l] = ((lr + 2.0) * rho2 - (lr + 1.0)) * rho_l;
    for (n = l + 4; n <= HSHFIT_N; n += 2) {
      HSHFIT_REAL nr = HSHFIT_CAST(n);
      HSHFIT_REAL k1 = 0.5 * (nr + lr) * (nr - lr) * (nr - 2.0);
      HSHFIT_REAL k2 = 2.0 * nr * (nr - 1.0) * (nr - 2.0);
      HSHFIT_REAL k3 = -lr * lr * (nr - 1.0) - nr * (nr - 1.0) * (nr - 2.0);
      HSHFIT_REAL k4 = -0.5 * nr * (nr + lr - 2.0) * (nr - lr - 2.0);
      t[n * (n + 1) / 2 + l] = ((k2 * rho2 + k3) * t[(n - 2) * (n - 1) / 2 + l] +
                                k4 * t[(n - 4) * (n - 3) / 2 + l]) * (1.0 / k1);
    }
  }
  for (n = 0; n <= HSHFIT_N; ++n)
    for (l = 0; l <= n; ++l) t[n * (n + 1) / 2 + l] *= sqrt((HSHFIT_CAST(n) + 1.0) / (2.0 * 3.14159265358979323846));
}
)";

// Single functions S_nm = Y_n^|m| Phi_m(phi), slot n^2 + n + m.
const char* kSingles = R"(
/* S_nm(theta, phi) = Y_n^|m|(theta) Phi_m(phi): Phi_0 = 1, Phi_m = sqrt(2) cos(m phi),
   Phi_-m = HSHFIT_SIGN^m sqrt(2) sin(m phi) (m > 0); slot n^2 + n + m. */
HSHFIT_FN void hshfit_singles(HSHFIT_REAL theta, HSHFIT_REAL phi, HSHFIT_OUT HSHFIT_REAL v[HSHFIT_NS]) {
  HSHFIT_REAL t[HSHFIT_NP];
  int n, m;
  hshfit_polar(theta, t);
  for (n = 0; n <= HSHFIT_N; ++n) {
    v[n * n + n] = t[n * (n + 1) / 2];
    for (m = 1; m <= n; ++m) {
      HSHFIT_REAL y = 1.4142135623730950488 * t[n * (n + 1) / 2 + m];
      HSHFIT_REAL sign = (m % 2 == 1) ? HSHFIT_SIGN : 1.0;
      v[n * n + n + m] = y * cos(HSHFIT_CAST(m) * phi);
      v[n * n + n - m] = sign * y * sin(HSHFIT_CAST(m) * phi);
    }
  }
}
)";

const char* kHalfDiff = R"(
/* atan2 wrapped to [0, 2 pi); 0 for the zero vector. */
HSHFIT_FN HSHFIT_REAL hshfit_azimuth(HSHFIT_REAL y, HSHFIT_REAL x) {
  HSHFIT_REAL two_pi = 6.283185307179586477;
  HSHFIT_REAL phi;
  if (x == 0.0 && y == 0.0) return 0.0;
  phi = HSHFIT_ATAN2(y, x);
  if (phi < 0.0) phi += two_pi;
  return phi >= two_pi ? 0.0 : phi;
}

/* Rusinkiewicz angles (theta_h, phi_h, theta_d, phi_d) of the pair, ordered
   canonically (theta, then phi) so that both orders give the same angles. */
HSHFIT_FN void hshfit_halfdiff(HSHFIT_REAL theta_i, HSHFIT_REAL phi_i, HSHFIT_REAL theta_o,
                               HSHFIT_REAL phi_o, HSHFIT_OUT HSHFIT_REAL hd[4]) {
  HSHFIT_REAL ti = theta_i, pi_ = phi_i, to = theta_o, po = phi_o;
  HSHFIT_REAL ix, iy, iz, ox, oy, oz, sx, sy, sz, rho, len, ct, st, cp, sp, wx, wy, dx, ex, ey, ez;
  if (theta_o < theta_i || (theta_o == theta_i && phi_o < phi_i)) {
    ti = theta_o; pi_ = phi_o; to = theta_i; po = phi_i;
  }
  ix = sin(ti) * cos(pi_); iy = sin(ti) * sin(pi_); iz = cos(ti);
  ox = sin(to) * cos(po); oy = sin(to) * sin(po); oz = cos(to);
  sx = ix + ox; sy = iy + oy; sz = iz + oz;
  rho = sqrt(sx * sx + sy * sy);
  len = sqrt(rho * rho + sz * sz);
  ct = 1.0; st = 0.0; cp = 1.0; sp = 0.0;
  if (len > 0.0) {
    ct = sz / len; st = rho / len;
    if (rho > 0.0) { cp = sx / rho; sp = sy / rho; }
  }
  hd[0] = (sx == 0.0 && sy == 0.0 && sz == 0.0) ? 0.0 : HSHFIT_ATAN2(rho, sz);
  hd[1] = hshfit_azimuth(sy, sx);
  wx = cp * ix + sp * iy;
  wy = -sp * ix + cp * iy;
  dx = ct * wx - st * iz;
  ex = ix - ox; ey = iy - oy; ez = iz - oz;
  hd[2] = HSHFIT_ATAN2(sqrt(ex * ex + ey * ey + ez * ez), sqrt(sx * sx + sy * sy + sz * sz));
  hd[3] = hshfit_azimuth(wy, dx);
}
)";

// The body of hshfit_model_eval after the tables (RESULT: the output array).
std::string EvalBody(Shape shape, Target target) {
  std::ostringstream os;
  os << "  int j, c;\n  HSHFIT_REAL v;\n";
  switch (shape) {
    case Shape::kAnisotropic:
      os << "  HSHFIT_REAL si[HSHFIT_NS], so[HSHFIT_NS];\n"
            "  hshfit_singles(theta_i, phi_i, si);\n"
            "  hshfit_singles(theta_o, phi_o, so);\n";
      break;
    case Shape::kIsotropic:
      os << "  HSHFIT_REAL ti[HSHFIT_NP], to[HSHFIT_NP];\n"
            "  HSHFIT_REAL dphi = phi_o - phi_i;\n"
            "  hshfit_polar(theta_i, ti);\n"
            "  hshfit_polar(theta_o, to);\n";
      break;
    case Shape::kHalfDiff:
      os << "  HSHFIT_REAL hd[4];\n  HSHFIT_REAL th[HSHFIT_NP], td[HSHFIT_NP];\n"
            "  hshfit_halfdiff(theta_i, phi_i, theta_o, phi_o, hd);\n"
            "  hshfit_polar(hd[0], th);\n"
            "  hshfit_polar(hd[2], td);\n";
      break;
    case Shape::kHalfDiffAniso:
      os << "  HSHFIT_REAL hd[4];\n  HSHFIT_REAL sh[HSHFIT_NS], sd[HSHFIT_NS];\n"
            "  hshfit_halfdiff(theta_i, phi_i, theta_o, phi_o, hd);\n"
            "  hshfit_singles(hd[0], hd[1], sh);\n"
            "  hshfit_singles(hd[2], hd[3], sd);\n";
      break;
  }
  os << "  for (c = 0; c < HSHFIT_C; ++c) RESULT[c] = 0.0;\n"
        "  for (j = 0; j < HSHFIT_K; ++j) {\n"
        "    int a = hshfit_term[3 * j], b = hshfit_term[3 * j + 1];\n";
  if (shape == Shape::kIsotropic || shape == Shape::kHalfDiff)
    os << "    int d = hshfit_term[3 * j + 2]; /* azimuthal degree */\n";
  switch (shape) {
    case Shape::kAnisotropic:
      os << "    v = hshfit_scale[j] * (si[a] * so[b] + si[b] * so[a]);\n";
      break;
    case Shape::kIsotropic:
      os << "    v = hshfit_scale[j] * (ti[a] * to[b] + ti[b] * to[a]) * cos(HSHFIT_CAST(d) * dphi);\n";
      break;
    case Shape::kHalfDiff:
      os << "    v = hshfit_scale[j] * th[a] * td[b] * cos(HSHFIT_CAST(d) * hd[3]);\n";
      break;
    case Shape::kHalfDiffAniso:
      os << "    v = hshfit_scale[j] * sh[a] * sd[b];\n";
      break;
  }
  os << "    for (c = 0; c < HSHFIT_C; ++c) RESULT[c] += v * hshfit_coef[HSHFIT_C * j + c];\n"
        "  }\n";
  if (target == Target::kBrdfCosCos)
    os << "  {\n"
          "    /* fitted f cos theta_i cos theta_o: back to f (cosines clamped at 1e-6) */\n"
          "    HSHFIT_REAL ci = cos(theta_i), co = cos(theta_o);\n"
          "    HSHFIT_REAL cc = (ci > 1e-6 ? ci : 1e-6) * (co > 1e-6 ? co : 1e-6);\n"
          "    for (c = 0; c < HSHFIT_C; ++c) RESULT[c] /= cc;\n"
          "  }\n";
  if (target == Target::kBrdfCosCosSoft) {
    std::ostringstream eps;
    eps.precision(17);
    eps << kSoftCosEps;
    os << "  {\n"
          "    /* fitted f sqrt(cos^2 theta_i + e^2) sqrt(cos^2 theta_o + e^2), e = "
       << eps.str()
       << ": back to f */\n"
          "    HSHFIT_REAL ci = cos(theta_i), co = cos(theta_o), e = HSHFIT_CAST("
       << eps.str()
       << ");\n"
          "    HSHFIT_REAL k;\n"
          "    ci = ci > 0.0 ? ci : 0.0;\n"
          "    co = co > 0.0 ? co : 0.0;\n"
          "    k = sqrt(ci * ci + e * e) * sqrt(co * co + e * e);\n"
          "    for (c = 0; c < HSHFIT_C; ++c) RESULT[c] /= k;\n"
          "  }\n";
  }
  return os.str();
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::string Source(const Model& model, Language lang, const std::string& source) {
  if (model.n_coefficients() == 0 || model.n_channels() == 0)
    throw hsh::Error("cannot export a model without coefficients");
  if (model.coefficients.rows() != model.n_coefficients())
    throw hsh::Error("model has " + std::to_string(model.coefficients.rows()) + " coefficient rows for " +
                     std::to_string(model.n_coefficients()) + " index entries");
  if (!model.coefficients.allFinite()) throw hsh::Error("model has non-finite coefficients");
  const std::vector<Term> terms = Terms(model);
  const Shape shape = ShapeOf(model.family);
  const int N = model.order, K = model.n_coefficients(), C = model.n_channels();
  std::ostringstream os;
  os << "/* hshfit model export (CONVENTIONS 8): " << hsh::ToString(model.family)
     << " order " << N << ", " << K << " coefficients, " << C << " channel(s):";
  for (const auto& ch : model.channels) os << " " << ch;
  os << "\n   fitted target " << ToString(model.target) << "; hshfit_model_eval returns the BRDF f (sr^-1).\n";
  if (!source.empty()) os << "   Source: " << Replace(source, "*/", "* /") << "\n";
  if (lang == Language::kC)
    os << "   Self-contained C99 (libm only):\n"
          "   void hshfit_model_eval(double theta_i, double phi_i, double theta_o, double phi_o, double* out);\n"
          "   radians (theta from the normal, phi in the tangent frame), out[0.." << C - 1 << "]. */\n";
  else
    os << "   GLSL, float precision:\n"
          "   void hshfit_model_eval(float theta_i, float phi_i, float theta_o, float phi_o,\n"
          "                          out float result[HSHFIT_C]);\n"
          "   radians (theta from the normal, phi in the tangent frame). */\n";
  os << (lang == Language::kC ? kPreambleC : kPreambleGlsl);
  os << "#define HSHFIT_N " << N << "\n#define HSHFIT_K " << K << "\n#define HSHFIT_C " << C << "\n"
     << "#define HSHFIT_NP " << hsh::LegendreCount(N) << "\n#define HSHFIT_NS " << (N + 1) * (N + 1) << "\n"
     << "#define HSHFIT_SIGN " << (IsZernike(model.family) ? "1.0" : "(-1.0)") << "\n";

  std::vector<int> ints;
  std::vector<double> scales, coefs;
  for (const Term& t : terms) {
    ints.insert(ints.end(), {t.a, t.b, t.degree});
    scales.push_back(t.scale);
  }
  for (int j = 0; j < K; ++j)
    for (int c = 0; c < C; ++c) coefs.push_back(model.coefficients(j, c));
  const auto num = [](double v) { return Number(v); };
  const auto integer = [](int v) { return std::to_string(v); };
  os << "\n/* Terms: (slot a, slot b, azimuthal degree) per coefficient; scale; coefficients [K][C]. */\n";
  os << Table(lang, "int", "hshfit_term", ints, integer);
  os << Table(lang, "HSHFIT_REAL", "hshfit_scale", scales, num);
  os << Table(lang, "HSHFIT_REAL", "hshfit_coef", coefs, num);

  os << (IsZernike(model.family) ? kZernike : kLegendre);
  if (shape == Shape::kAnisotropic || shape == Shape::kHalfDiffAniso) os << kSingles;
  if (shape == Shape::kHalfDiff || shape == Shape::kHalfDiffAniso) os << kHalfDiff;

  std::string body = EvalBody(shape, model.target);
  os << "\n/* f(u_i, u_o) per channel, sr^-1. */\n";
  if (lang == Language::kC) {
    os << "void hshfit_model_eval(double theta_i, double phi_i, double theta_o, double phi_o, double* out) {\n";
    body = Replace(body, "RESULT", "out");
  } else {
    os << "void hshfit_model_eval(float theta_i, float phi_i, float theta_o, float phi_o,\n"
          "                       out float result[HSHFIT_C]) {\n";
    body = Replace(body, "RESULT", "result");
  }
  os << body << "}\n";
  return os.str();
}

}  // namespace

std::string ModelSourceC(const Model& model, const std::string& source) {
  return Source(model, Language::kC, source);
}

std::string ModelSourceGlsl(const Model& model, const std::string& source) {
  return Source(model, Language::kGlsl, source);
}

}  // namespace hshfit
