#include "hshfit/model_file.h"

#include <openssl/evp.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>

#include "internal/hdf5_util.h"
#include "internal/model_datasets.h"
#include "hsh/error.h"

namespace hshfit {
namespace {

constexpr const char* kFormat = "hsh-model";
constexpr int kFormatVersion = 1;
// Root attributes with a field of their own in Model; every other root
// attribute is a Model::numbers or Model::strings entry.
const std::set<std::string> kReserved = {"format", "format_version", "basis",        "order", "target",
                                         "channels", "lambda",         "solver",       "link",  "theta_h_warp",
                                         "theta_d_order", "phi_d_order", "coscos_eps"};
// Models whose full basis is larger than this are rejected on reading: the
// index check builds the basis (helmholtz-hsh order 40 has 1.4e6 functions).
constexpr long long kMaxBasisSize = 5'000'000;

using IntMatrix = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>;

template <typename T>
T Parse(const h5::File& f, const std::string& what, T (*parse)(const std::string&),
        const std::string& text) {
  try {
    return parse(text);
  } catch (const hsh::Error& e) {
    f.Fail(what, e.what());
  }
}

void ReadCoefficients(const h5::File& f, Model* m) {
  const Eigen::Index k = m->n_coefficients();
  if (f.Shape("/model/coefficients").size() != 2)
    f.Fail("/model/coefficients", "expected a 2-D dataset [K, C]");
  m->coefficients = f.ReadDoubles("/model/coefficients");
  if (m->coefficients.rows() != k)
    f.Fail("/model/coefficients", std::to_string(m->coefficients.rows()) +
                                      " rows, /model/index has K = " + std::to_string(k));
  if (m->coefficients.cols() == 0) f.Fail("/model/coefficients", "no channels (C = 0)");
  if (!m->coefficients.allFinite()) f.Fail("/model/coefficients", "contains NaN or inf");
  if (static_cast<Eigen::Index>(m->channels.size()) != m->coefficients.cols())
    f.Fail("attribute channels", std::to_string(m->channels.size()) + " names for " +
                                     std::to_string(m->coefficients.cols()) + " coefficient columns");

  if (f.HasObject("/model/covariance")) {
    m->covariance = f.ReadDoubles("/model/covariance");
    if (m->covariance.rows() != k || m->covariance.cols() != k)
      f.Fail("/model/covariance", "expected shape [K, K] with K = " + std::to_string(k));
  }
  if (f.HasObject("/model/sigma2")) {
    if (f.Shape("/model/sigma2").size() != 1) f.Fail("/model/sigma2", "expected a 1-D dataset [C]");
    m->sigma2 = f.ReadDoubles("/model/sigma2").col(0);
    if (m->sigma2.size() != m->coefficients.cols())
      f.Fail("/model/sigma2", "length " + std::to_string(m->sigma2.size()) + ", expected C = " +
                                  std::to_string(m->coefficients.cols()));
  }
  // Optional (prediction intervals; absent in files written before it):
  // row c = (a_c, b_c) of var_noise,c = a_c + b_c y_hat^2 (model.h).
  if (f.HasObject("/model/noise")) {
    if (f.Shape("/model/noise").size() != 2) f.Fail("/model/noise", "expected a 2-D dataset [C, 2]");
    m->noise = f.ReadDoubles("/model/noise");
    if (m->noise.rows() != m->coefficients.cols() || m->noise.cols() != 2)
      f.Fail("/model/noise", "shape [" + std::to_string(m->noise.rows()) + ", " + std::to_string(m->noise.cols()) +
                                 "], expected [C, 2] with C = " + std::to_string(m->coefficients.cols()));
    if (!m->noise.allFinite() || (m->noise.array() < 0).any())
      f.Fail("/model/noise", "entries must be finite and >= 0 (noise variances)");
  }
  // Optional (absent in older files: factor 1): phi_c >= 1 on se^2 (model.h).
  if (f.HasObject("/model/se_inflation")) {
    if (f.Shape("/model/se_inflation").size() != 1) f.Fail("/model/se_inflation", "expected a 1-D dataset [C]");
    m->se_inflation = f.ReadDoubles("/model/se_inflation").col(0);
    if (m->se_inflation.size() != m->coefficients.cols())
      f.Fail("/model/se_inflation", "length " + std::to_string(m->se_inflation.size()) + ", expected C = " +
                                        std::to_string(m->coefficients.cols()));
    if (!m->se_inflation.allFinite() || (m->se_inflation.array() < 1).any())
      f.Fail("/model/se_inflation", "entries must be finite and >= 1 (factors on the coefficient variance)");
  }
}

}  // namespace

void ReadModelAttributes(const h5::File& f, Model* out) {
  Model& m = *out;
  m.family = Parse(f, "attribute basis", hsh::FamilyFromString, f.ReadString("/", "basis"));
  const long long order = f.ReadInteger("/", "order");
  if (order < 0 || order > hsh::kMaxOrder)
    f.Fail("attribute order", std::to_string(order) + " out of range [0, " +
                                  std::to_string(hsh::kMaxOrder) + "]");
  m.order = static_cast<int>(order);
  if (hsh::BasisSize(m.family, m.order) > kMaxBasisSize)
    f.Fail("attribute order", "basis " + hsh::ToString(m.family) + " of order " +
                                  std::to_string(order) + " is too large");
  if (f.HasAttribute("/", "target"))
    m.target = Parse(f, "attribute target", TargetFromString, f.ReadString("/", "target"));
  if (m.target == Target::kBrdfCosCosSoft) {
    // eps is fixed by the target's definition (model.h); the file states it
    // for readers outside hshfit, and a different one is another quantity.
    if (!f.HasAttribute("/", "coscos_eps")) f.Fail("attribute coscos_eps", "missing (needed by target brdf-coscos-soft)");
    const double eps = f.ReadDouble("/", "coscos_eps");
    if (eps != kSoftCosEps)
      f.Fail("attribute coscos_eps", std::to_string(eps) + " is not " + std::to_string(kSoftCosEps) +
                                         ", the eps of target brdf-coscos-soft");
  }
  // Optional, added to format_version 1 (absent: unwarped, identity link).
  if (f.HasAttribute("/", "theta_h_warp")) {
    m.theta_h_warp = f.ReadDouble("/", "theta_h_warp");
    if (const std::string why = ThetaHWarpProblem(m.family, m.theta_h_warp); !why.empty())
      f.Fail("attribute theta_h_warp", why);
  }
  for (const auto& [name, cap] : {std::pair<const char*, int*>{"theta_d_order", &m.caps.theta_d},
                                   std::pair<const char*, int*>{"phi_d_order", &m.caps.phi_d}}) {
    if (!f.HasAttribute("/", name)) continue;
    const long long v = f.ReadInteger("/", name);
    if (v < 0 || v > m.order)
      f.Fail(std::string("attribute ") + name, std::to_string(v) + " out of range [0, order " + std::to_string(m.order) + "]");
    *cap = static_cast<int>(v);
  }
  if (const std::string why = DegreeCapsProblem(m.family, m.order, m.caps); !why.empty())
    f.Fail("attribute theta_d_order/phi_d_order", why);
  m.caps = hsh::NormalizedCaps(m.order, m.caps);
  if (f.HasAttribute("/", "link"))
    m.link = Parse(f, "attribute link", LinkFromString, f.ReadString("/", "link"));
  if (!f.HasAttribute("/", "channels")) f.Fail("attribute channels", "missing");
  m.channels = f.ReadStrings("/", "channels");
  if (f.HasAttribute("/", "lambda")) m.lambda = f.ReadDouble("/", "lambda");
  if (!std::isfinite(m.lambda) || m.lambda < 0) f.Fail("attribute lambda", "must be finite and >= 0");
  if (f.HasAttribute("/", "solver")) m.solver = f.ReadString("/", "solver");

  for (const std::string& name : f.AttributeNames("/")) {
    if (kReserved.count(name)) continue;
    switch (f.KindOfAttribute("/", name)) {
      case h5::AttributeKind::kFloat:
      case h5::AttributeKind::kInteger:
        m.numbers[name] = f.ReadDouble("/", name);
        break;
      case h5::AttributeKind::kString:
        m.strings[name] = f.ReadString("/", name);
        break;
      default:
        break;  // other kinds (arrays, compounds) carry nothing Model keeps
    }
  }
  // The degrees of freedom of se_inflation's estimate (noise_model.h).
  if (const auto it = m.numbers.find("se_inflation_dof");
      it != m.numbers.end() && !(std::isfinite(it->second) && it->second >= 1))
    f.Fail("attribute se_inflation_dof", std::to_string(it->second) + " (must be finite and >= 1)");
}

void ReadModelIndex(const h5::File& f, Model* m) {
  const IntMatrix index = f.ReadIntegers("/model/index");
  if (f.Shape("/model/index").size() != 2 || index.cols() != 4)
    f.Fail("/model/index", "expected shape [K, 4]");
  if (index.rows() == 0) f.Fail("/model/index", "empty dataset (no coefficients)");
  m->index.clear();
  for (Eigen::Index r = 0; r < index.rows(); ++r)
    m->index.push_back({index(r, 0), index(r, 1), index(r, 2), index(r, 3)});
}

void CheckModelIndex(const h5::File& f, const Model& m) {
  try {
    m.MakeBasis();
  } catch (const hsh::Error& e) {
    f.Fail("/model/index", e.what());
  }
}

Model ReadModel(const std::string& path) {
  const h5::File f = h5::File::OpenRead(path);
  h5::CheckFormat(f, kFormat, kFormatVersion);
  Model m;
  ReadModelAttributes(f, &m);
  ReadModelIndex(f, &m);
  ReadCoefficients(f, &m);
  CheckModelIndex(f, m);
  return m;
}

void CheckModelAttributes(const std::string& path, const Model& m) {
  auto fail = [&](const std::string& what) { throw hsh::Error(path + ": " + what); };
  for (const auto& [name, v] : m.numbers) {
    (void)v;
    if (kReserved.count(name) || m.strings.count(name))
      fail("attribute name '" + name + "' is reserved or used twice");
  }
  for (const auto& [name, v] : m.strings) {
    (void)v;
    if (kReserved.count(name)) fail("attribute name '" + name + "' is reserved");
  }
  try {
    m.MakeBasis();
  } catch (const hsh::Error& e) {
    fail(e.what());
  }
}

void WriteModelAttributes(h5::File& f, const Model& m, const std::string& format, int version) {
  h5::WriteFormat(f, format, version);
  f.WriteString("/", "basis", hsh::ToString(m.family));
  f.WriteInteger("/", "order", m.order);
  f.WriteString("/", "target", ToString(m.target));
  if (m.target == Target::kBrdfCosCosSoft) f.WriteDouble("/", "coscos_eps", kSoftCosEps);
  // Written only when not the default, so that unwarped identity-link
  // models are the files they always were.
  if (m.theta_h_warp != 1.0) f.WriteDouble("/", "theta_h_warp", m.theta_h_warp);
  if (m.caps.theta_d >= 0) f.WriteInteger("/", "theta_d_order", m.caps.theta_d);
  if (m.caps.phi_d >= 0) f.WriteInteger("/", "phi_d_order", m.caps.phi_d);
  if (m.link != Link::kIdentity) f.WriteString("/", "link", ToString(m.link));
  f.WriteStrings("/", "channels", m.channels);
  f.WriteDouble("/", "lambda", m.lambda);
  f.WriteString("/", "solver", m.solver);
  for (const auto& [name, v] : m.numbers) f.WriteDouble("/", name, v);
  for (const auto& [name, v] : m.strings) f.WriteString("/", name, v);
  IntMatrix index(m.n_coefficients(), 4);
  for (int k = 0; k < m.n_coefficients(); ++k)
    index.row(k) << m.index[k].n, m.index[k].m, m.index[k].p, m.index[k].q;
  f.CreateGroup("/model");
  f.WriteIntegers("/model/index", index);
}

void WriteModel(const std::string& path, const Model& m) {
  auto fail = [&](const std::string& what) { throw hsh::Error(path + ": " + what); };
  if (m.coefficients.rows() != m.n_coefficients() || m.coefficients.cols() == 0)
    fail("coefficients must be K x C with K = " + std::to_string(m.n_coefficients()) + ", C > 0");
  if (static_cast<Eigen::Index>(m.channels.size()) != m.coefficients.cols())
    fail(std::to_string(m.channels.size()) + " channel names for " +
         std::to_string(m.coefficients.cols()) + " coefficient columns");
  if (m.noise.size() && (m.noise.rows() != m.coefficients.cols() || m.noise.cols() != 2))
    fail("noise model must be C x 2 (a, b per channel)");
  if (m.se_inflation.size() && m.se_inflation.size() != m.coefficients.cols())
    fail("se_inflation must have one entry per channel");
  CheckModelAttributes(path, m);
  h5::WriteAtomically(path, [&](h5::File& f) {
    WriteModelAttributes(f, m, kFormat, kFormatVersion);
    f.WriteDoubles("/model/coefficients", m.coefficients, 2);
    if (m.covariance.size()) f.WriteDoubles("/model/covariance", m.covariance, 2);
    if (m.sigma2.size()) f.WriteDoubles("/model/sigma2", m.sigma2, 1);
    if (m.noise.size()) f.WriteDoubles("/model/noise", m.noise, 2);
    if (m.se_inflation.size()) f.WriteDoubles("/model/se_inflation", m.se_inflation, 1);
  });
}

std::string Sha256File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw hsh::Error(path + ": cannot open for reading");
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw hsh::Error(path + ": SHA-256 unavailable");
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize got = in.gcount();
    if (got > 0) EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<size_t>(got));
  }
  if (in.bad()) throw hsh::Error(path + ": read error");
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &len);
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int k = 0; k < len; ++k) {
    hex += kHex[digest[k] >> 4];
    hex += kHex[digest[k] & 15];
  }
  return hex;
}

}  // namespace hshfit
