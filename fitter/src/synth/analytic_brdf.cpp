#include "hshfit/analytic_brdf.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

using hsh::kPi;

constexpr internal::EnumName<BrdfModel> kModels[] = {
    {BrdfModel::kCookTorrance, "cook-torrance"},
    {BrdfModel::kOrenNayar, "oren-nayar"},
    {BrdfModel::kCookTorranceAniso, "cook-torrance-aniso"},
};

// A direction with theta clamped to [0, pi/2] and its cosine to >= kMinCos
// (header comment), as the scalars and the vector the models use.
struct ClampedDirection {
  double theta, cos_theta, sin_theta, cos_phi, sin_phi;
  Eigen::Vector3d u;
  explicit ClampedDirection(const hsh::Direction& d)
      : theta(std::clamp(d.theta, 0.0, kPi / 2)),
        cos_theta(std::max(std::cos(theta), kMinCos)),
        sin_theta(std::sin(theta)),
        cos_phi(std::cos(d.phi)),
        sin_phi(std::sin(d.phi)),
        u(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta) {}
};

// The microfacet specular lobe rho_s F D G / (4 c_i c_o) with the Beckmann
// distribution of slope widths (m_x along t = (cos phi_a, sin phi_a, 0),
// m_y across). Symmetric in (in, out) as a formula; bitwise symmetry comes
// from AnalyticBrdf::Evaluate's canonical order (with FMA contraction, e.g.
// s_x = fma(sin t_i, cos p_i, sin t_o cos p_o), the written order matters).
class Microfacet {
 public:
  Microfacet(double m_x, double m_y, double phi_a, double n_ior)
      : m_x_(m_x), m_y_(m_y), cos_a_(std::cos(phi_a)), sin_a_(std::sin(phi_a)), n_ior_(n_ior) {}

  double Lobe(const ClampedDirection& in, const ClampedDirection& out) const {
    const Eigen::Vector3d s = in.u + out.u;  // s_z >= 2 kMinCos > 0
    const double len = s.norm();
    const double cos_h = s.z() / len;
    const double cos_d = std::min(1.0, len / 2);  // u_i . h = u_o . h = |s| / 2
    const double g = std::min(1.0, 2 * cos_h * std::min(in.cos_theta, out.cos_theta) / cos_d);
    return FresnelDielectric(cos_d, n_ior_) * D(s, cos_h) * g /
           (4 * (in.cos_theta * out.cos_theta));
  }

 private:
  // Beckmann D of the half vector s / |s|: exp(-(slope_t^2 / m_x^2 +
  // slope_b^2 / m_y^2)) / (pi m_x m_y cos^4 t_h), slopes = s_t / s_z, s_b / s_z.
  double D(const Eigen::Vector3d& s, double cos_h) const {
    double q;
    if (m_x_ == m_y_) {  // isotropic: tan^2 t_h / m^2, independent of phi_a
      q = (s.x() * s.x() + s.y() * s.y()) / (s.z() * s.z()) / (m_x_ * m_x_);
    } else {
      const double st = (cos_a_ * s.x() + sin_a_ * s.y()) / (s.z() * m_x_);
      const double sb = (cos_a_ * s.y() - sin_a_ * s.x()) / (s.z() * m_y_);
      q = st * st + sb * sb;
    }
    const double c2 = cos_h * cos_h;
    return std::exp(-q) / (kPi * m_x_ * m_y_ * c2 * c2);
  }

  double m_x_, m_y_, cos_a_, sin_a_, n_ior_;
};

class CookTorrance : public AnalyticBrdf {
 public:
  CookTorrance(BrdfModel model, const BrdfParameters& p)
      : model_(model),
        p_(p),
        lobe_(model == BrdfModel::kCookTorrance ? p.at("m") : p.at("m_x"),
              model == BrdfModel::kCookTorrance ? p.at("m") : p.at("m_y"),
              model == BrdfModel::kCookTorrance ? 0.0 : p.at("phi_a"), p.at("n_ior")),
        rho_d_(p.at("rho_d")),
        rho_s_(p.at("rho_s")) {}

  double EvaluateOrdered(const hsh::Direction& in, const hsh::Direction& out) const override {
    const ClampedDirection a(in), b(out);
    return rho_d_ / kPi + rho_s_ * lobe_.Lobe(a, b);
  }
  BrdfModel model() const override { return model_; }
  bool isotropic() const override {
    return model_ == BrdfModel::kCookTorrance || p_.at("m_x") == p_.at("m_y");
  }
  BrdfParameters parameters() const override { return p_; }

 private:
  BrdfModel model_;
  BrdfParameters p_;
  Microfacet lobe_;
  double rho_d_, rho_s_;
};

class OrenNayar : public AnalyticBrdf {
 public:
  explicit OrenNayar(const BrdfParameters& p) : p_(p), rho_(p.at("rho")) {
    const double s2 = p.at("sigma") * p.at("sigma");
    a_ = 1 - 0.5 * s2 / (s2 + 0.33);
    b_ = 0.45 * s2 / (s2 + 0.09);
  }

  double EvaluateOrdered(const hsh::Direction& in, const hsh::Direction& out) const override {
    const ClampedDirection a(in), b(out);
    const ClampedDirection& hi = a.theta >= b.theta ? a : b;  // alpha = max
    const ClampedDirection& lo = a.theta >= b.theta ? b : a;  // beta = min
    // cos(phi_o - phi_i) written symmetrically in the two azimuths.
    const double cos_dphi = std::max(0.0, a.cos_phi * b.cos_phi + a.sin_phi * b.sin_phi);
    return rho_ / kPi * (a_ + b_ * cos_dphi * hi.sin_theta * (lo.sin_theta / lo.cos_theta));
  }
  BrdfModel model() const override { return BrdfModel::kOrenNayar; }
  bool isotropic() const override { return true; }
  BrdfParameters parameters() const override { return p_; }

 private:
  BrdfParameters p_;
  double rho_, a_, b_;
};

std::string Format(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void Require(bool ok, BrdfModel model, const std::string& what, double value) {
  if (!ok || !std::isfinite(value))
    throw hsh::Error(ToString(model) + ": " + what + " (got " + Format(value) + ")");
}

void Validate(BrdfModel model, const BrdfParameters& p) {
  for (const auto& [name, v] : p) Require(std::isfinite(v), model, name + " must be finite", v);
  if (model == BrdfModel::kOrenNayar) {
    Require(p.at("rho") >= 0 && p.at("rho") <= 1, model, "rho must be in [0, 1]", p.at("rho"));
    Require(p.at("sigma") >= 0 && p.at("sigma") <= kPi / 2, model,
            "sigma must be in [0, pi/2] radians", p.at("sigma"));
    return;
  }
  const char* widths[] = {"m", "m_x", "m_y"};
  for (const char* w : widths)
    if (p.count(w)) Require(p.at(w) > 0, model, std::string(w) + " must be > 0", p.at(w));
  Require(p.at("rho_s") >= 0, model, "rho_s must be >= 0", p.at("rho_s"));
  Require(p.at("rho_d") >= 0, model, "rho_d must be >= 0", p.at("rho_d"));
  Require(p.at("rho_s") + p.at("rho_d") <= 1 + 1e-12, model,
          "rho_s + rho_d must be <= 1 (energy conservation)", p.at("rho_s") + p.at("rho_d"));
  Require(p.at("n_ior") > 0, model, "n_ior must be > 0", p.at("n_ior"));
}

}  // namespace

std::string ToString(BrdfModel model) { return internal::EnumToString(kModels, model, "BRDF model"); }

BrdfModel BrdfModelFromString(const std::string& name) {
  return internal::EnumFromString(kModels, name, "BRDF model");
}

std::vector<BrdfModel> AllBrdfModels() { return internal::AllEnumValues(kModels); }

double AnalyticBrdf::Evaluate(const hsh::Direction& in, const hsh::Direction& out) const {
  const bool ordered = in.theta < out.theta || (in.theta == out.theta && in.phi <= out.phi);
  return ordered ? EvaluateOrdered(in, out) : EvaluateOrdered(out, in);
}

Eigen::VectorXd AnalyticBrdf::Evaluate(const hsh::DirectionPairs& pairs) const {
  Eigen::VectorXd f(pairs.size());
  for (Eigen::Index s = 0; s < pairs.size(); ++s) f[s] = Evaluate(pairs.in(s), pairs.out(s));
  return f;
}

std::string AnalyticBrdf::Describe() const {
  std::string s = name() + "(";
  bool first = true;
  for (const auto& [k, v] : parameters()) {
    s += (first ? "" : ", ") + k + "=" + Format(v);
    first = false;
  }
  return s + ")";
}

BrdfParameters DefaultParameters(BrdfModel model) {
  const double rho_s = SkinStatistics::kMeanRhoS;
  switch (model) {
    case BrdfModel::kCookTorrance:
      return {{"m", SkinStatistics::kMeanM}, {"rho_s", rho_s}, {"rho_d", 1 - rho_s},
              {"n_ior", SkinStatistics::kNIor}};
    case BrdfModel::kOrenNayar:
      return {{"rho", 1.0}, {"sigma", 0.5}};
    case BrdfModel::kCookTorranceAniso:
      return {{"m_x", 0.2}, {"m_y", 0.4}, {"phi_a", 0.0}, {"rho_s", rho_s}, {"rho_d", 1 - rho_s},
              {"n_ior", SkinStatistics::kNIor}};
  }
  throw hsh::PreconditionError("unknown BRDF model");
}

std::unique_ptr<AnalyticBrdf> MakeAnalyticBrdf(BrdfModel model, const BrdfParameters& parameters) {
  BrdfParameters p = DefaultParameters(model);
  std::string valid;
  for (const auto& [k, v] : p) valid += (valid.empty() ? "" : ", ") + k;
  for (const auto& [k, v] : parameters) {
    if (!p.count(k))
      throw hsh::Error(ToString(model) + ": unknown parameter '" + k + "' (parameters: " + valid +
                       ")");
    p[k] = v;
  }
  if (p.count("rho_d") && !parameters.count("rho_d")) p["rho_d"] = 1 - p["rho_s"];
  Validate(model, p);
  if (model == BrdfModel::kOrenNayar) return std::make_unique<OrenNayar>(p);
  return std::make_unique<CookTorrance>(model, p);
}

std::unique_ptr<AnalyticBrdf> MakeAnalyticBrdf(const std::string& model,
                                               const BrdfParameters& parameters) {
  return MakeAnalyticBrdf(BrdfModelFromString(model), parameters);
}

double FresnelDielectric(double c, double n_ior) {
  const double g2 = n_ior * n_ior - 1 + c * c;
  if (g2 < 0) return 1.0;  // total internal reflection
  const double g = std::sqrt(g2);
  const double r = (g - c) / (g + c);
  const double t = (c * (g + c) - 1) / (c * (g - c) + 1);
  return 0.5 * r * r * (1 + t * t);
}

BrdfParameters SampleSkinParameters(Rng& rng) {
  const double m = std::clamp(SkinStatistics::kMeanM + SkinStatistics::kStdM * rng.Normal(),
                              SkinStatistics::kMinM, SkinStatistics::kMaxM);
  const double rho_s =
      std::clamp(SkinStatistics::kMeanRhoS + SkinStatistics::kStdRhoS * rng.Normal(), 0.0, 1.0);
  return {{"m", m}, {"rho_s", rho_s}, {"rho_d", 1 - rho_s}, {"n_ior", SkinStatistics::kNIor}};
}

std::vector<BrdfParameters> SampleSkinParameters(int count, std::uint64_t seed) {
  HSH_CHECK(count >= 0, "count must be >= 0");
  Rng rng(seed);
  std::vector<BrdfParameters> all;
  for (int k = 0; k < count; ++k) all.push_back(SampleSkinParameters(rng));
  return all;
}

}  // namespace hshfit
