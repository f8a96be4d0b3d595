// Analytic BRDFs (sr^-1) for synthetic data, exactly as CONVENTIONS.md
// section 4. Directions follow section 1: u_i towards the light, u_o towards
// the viewer, both pointing away from the surface, theta from the normal.
//
// Shared notation: c_i = cos t_i, c_o = cos t_o, s = u_i + u_o,
// h = s / |s| (half vector), cos t_h = h_z, cos t_d = u_i . h = u_o . h = |s| / 2.
//
// Cook-Torrance ("cook-torrance"; rho_d, rho_s, m, n_ior):
//   f = rho_d / pi + rho_s F(cos t_d) D(t_h) G / (4 c_i c_o)
//   D = exp(-tan^2 t_h / m^2) / (pi m^2 cos^4 t_h)          (normalised Beckmann)
//   F(c) = (g - c)^2 / (2 (g + c)^2) * (1 + ((c (g + c) - 1) / (c (g - c) + 1))^2),
//          g = sqrt(n_ior^2 - 1 + c^2); F = 1 when g^2 < 0 (total internal
//          reflection, n_ior < 1). Exact unpolarised dielectric Fresnel, not
//          divided by F(1).
//   G = min(1, 2 cos t_h c_o / cos t_d, 2 cos t_h c_i / cos t_d)   (V-cavity)
//   Defaults = the paper's skin means: m 0.3032, rho_s 0.3753,
//   rho_d = 1 - rho_s (when not given), n_ior 1.4433.
//
// Oren-Nayar qualitative model ("oren-nayar"; rho, sigma in radians):
//   f = (rho / pi) (A + B max(0, cos dphi) sin alpha tan beta),
//   A = 1 - 0.5 s^2 / (s^2 + 0.33), B = 0.45 s^2 / (s^2 + 0.09), s = sigma,
//   alpha = max(t_i, t_o), beta = min(t_i, t_o), dphi = phi_o - phi_i.
//   Defaults rho 1, sigma 0.5. sigma = 0 gives exactly rho / pi.
//   NOTE: this model is not energy conserving at grazing incidence: as
//   t_i -> pi/2 its directional albedo tends to rho (A + B / 2), which exceeds
//   rho for 0 < sigma < 0.326 (sigma^2 < 0.02925 / 0.275; by up to 1.518 % at
//   sigma = 0.1985). See tests/fitter/synth/analytic_brdf_test.cpp.
//
// Anisotropic Cook-Torrance ("cook-torrance-aniso"; rho_d, rho_s, m_x, m_y,
// phi_a, n_ior): the Cook-Torrance formula above with the anisotropic
// Beckmann distribution
//   D = exp(-((h . t)^2 / m_x^2 + (h . b)^2 / m_y^2) / h_z^2) / (pi m_x m_y h_z^4),
//   t = (cos phi_a, sin phi_a, 0), b = (-sin phi_a, cos phi_a, 0),
// i.e. roughness m_x along the tangent at azimuth phi_a and m_y across it.
// m_x = m_y = m reduces to "cook-torrance". Defaults: m_x 0.2, m_y 0.4,
// phi_a 0, and rho_s, rho_d, n_ior as for cook-torrance.
// Why this model and not Ward: (1) reciprocity: D depends on h only, h and
// cos t_d = |s|/2 are symmetric in (u_i, u_o), and G and c_i c_o are
// symmetric, so f(a, b) = f(b, a) (and bit for bit, as every model is
// evaluated on the canonically ordered pair, see Evaluate); (2) albedo <= 1: D is
// normalised (integral D cos t_h d omega_h = 1) and even under h -> (-h_x,
// -h_y, h_z), so it is a mixture of symmetric V-cavities, for which the
// masking G1(u, h) = min(1, 2 cos t_h cos t_u / (u . h)) conserves projected
// area exactly (Heitz 2014, "Understanding the masking-shadowing function"):
// integral G1(u_i, h) (u_i . h) D d omega_h = c_i. Since G <= G1(u_i, h),
// F <= 1 and d omega_o = 4 cos t_d d omega_h, the specular albedo is <= 1 and
// the total albedo is <= rho_d + rho_s <= 1. The same argument covers the
// isotropic model. Ward's 1 / sqrt(c_i c_o) normalisation has no such bound
// (its albedo exceeds 1 towards grazing). Measured (furnace test, rho_s = 1,
// rho_d = 0, theta_i up to 89.9 degrees): specular albedo at most 0.843
// (isotropic, m = 0.05 at 89.9 degrees) and 0.685 (anisotropic widths in
// [0.05, 0.6]).
//
// Horizon (theta = pi/2, where c = 0): every cosine is clamped from below to
// kMinCos = 1e-9 (and theta to [0, pi/2]) before use, both in the scalar
// cosines and in the z component of the direction vectors. So a direction
// within ~1e-9 rad of the horizon is evaluated as at polar angle
// acos(1e-9). Every value is finite and non-negative: s_z >= 2 kMinCos > 0,
// so h is defined even for u_i = -u_o at the horizon (there h = normal and
// the value is large, as the models diverge there). Cook-Torrance with only
// one direction at the horizon is close to its finite limit, since G / c_o
// stays bounded.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hsh/direction.h"

namespace hshfit {

class Rng;

// Smallest cosine used in evaluations (see the header comment).
constexpr double kMinCos = 1e-9;

enum class BrdfModel {
  kCookTorrance,       // "cook-torrance"
  kOrenNayar,          // "oren-nayar"
  kCookTorranceAniso,  // "cook-torrance-aniso"
};
std::string ToString(BrdfModel model);
// Throws hsh::Error listing the valid names when `name` is not one.
BrdfModel BrdfModelFromString(const std::string& name);
std::vector<BrdfModel> AllBrdfModels();

// Parameter names -> values (e.g. {"rho_s", 0.3753}, {"m", 0.3032}).
using BrdfParameters = std::map<std::string, double>;

class AnalyticBrdf {
 public:
  virtual ~AnalyticBrdf() = default;
  // f(u_i, u_o) in sr^-1; finite and >= 0 for every direction with theta in
  // [0, pi/2] (+ tolerance). Exactly reciprocal: the pair is put in a
  // canonical order (lexicographic in (theta, phi)) before the model's
  // formula runs, so f(a, b) and f(b, a) are the same floating-point
  // computation whatever the compiler contracts or reorders.
  double Evaluate(const hsh::Direction& in, const hsh::Direction& out) const;
  // f at every pair of the batch.
  Eigen::VectorXd Evaluate(const hsh::DirectionPairs& pairs) const;
  virtual BrdfModel model() const = 0;
  std::string name() const { return ToString(model()); }
  // True when f depends on the azimuths only through phi_o - phi_i.
  virtual bool isotropic() const = 0;
  // All parameters, defaults filled in.
  virtual BrdfParameters parameters() const = 0;
  // "cook-torrance(m=0.3032, n_ior=1.4433, rho_d=0.6247, rho_s=0.3753)".
  std::string Describe() const;

 protected:
  // The model's formula; called with (a, b) in canonical order.
  virtual double EvaluateOrdered(const hsh::Direction& a, const hsh::Direction& b) const = 0;
};

// The default parameters of a model (the paper's skin means for the
// Cook-Torrance models, rho 1 and sigma 0.5 for Oren-Nayar).
BrdfParameters DefaultParameters(BrdfModel model);

// Builds a model; `parameters` overrides the defaults. For the Cook-Torrance
// models rho_d defaults to 1 - rho_s (with the given rho_s). Throws hsh::Error
// for a name that does not apply to the model or a value out of range:
// m, m_x, m_y > 0; rho_s, rho_d >= 0 with rho_s + rho_d <= 1; n_ior > 0;
// 0 <= rho <= 1; 0 <= sigma <= pi/2; all finite.
std::unique_ptr<AnalyticBrdf> MakeAnalyticBrdf(BrdfModel model, const BrdfParameters& parameters = {});
std::unique_ptr<AnalyticBrdf> MakeAnalyticBrdf(const std::string& model,
                                               const BrdfParameters& parameters = {});

// Exact unpolarised Fresnel reflectance of a dielectric of relative index
// n_ior at incidence cosine c in [0, 1] (formula above).
double FresnelDielectric(double c, double n_ior);

// The paper's skin statistics (Cook-Torrance): m ~ N(0.3032, 0.0891),
// rho_s ~ N(0.3753, 0.1655), rho_d = 1 - rho_s, n_ior = 1.4433.
struct SkinStatistics {
  static constexpr double kMeanM = 0.3032, kStdM = 0.0891;
  static constexpr double kMeanRhoS = 0.3753, kStdRhoS = 0.1655;
  static constexpr double kNIor = 1.4433;
  // Clipping of the normal draws: m to [kMinM, kMaxM] (m must be > 0, and
  // below 0.05 the specular peak is too sharp for the quadratures the tests
  // use; these bounds are mean -2.84 / +3.33 standard deviations, so about
  // 0.2 % and 0.04 % of the draws are clipped), rho_s to [0, 1] (so that
  // rho_d = 1 - rho_s >= 0; about 1.2 % of the draws clip at 0).
  static constexpr double kMinM = 0.05, kMaxM = 0.6;
};
// One draw of Cook-Torrance parameters {m, rho_s, rho_d, n_ior} from the
// skin statistics (clipped as documented above).
BrdfParameters SampleSkinParameters(Rng& rng);
// `count` draws from std::mt19937_64 seeded with `seed` (reproducible).
std::vector<BrdfParameters> SampleSkinParameters(int count, std::uint64_t seed);

}  // namespace hshfit
