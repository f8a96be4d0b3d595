// Direction-pair samplers for synthetic measurements, reproducible by a
// 64-bit seed on every platform: the only random source is std::mt19937_64
// (whose output sequence the C++ standard fixes) with the transforms of Rng
// below; no std:: distribution is used (their output differs between
// standard libraries).
//
// Every sampler returns directions with theta in [0, pi/2] and phi in
// [0, 2 pi) (CONVENTIONS.md section 1).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "hsh/direction.h"

namespace hshfit {

// Seeded random numbers with portable transforms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits: (x >> 11) * 2^-53.
  double Uniform();
  // Standard normal by the Box-Muller transform of two Uniform() draws
  // (r = sqrt(-2 ln(1 - u1)), angle 2 pi u2); the second value of each pair
  // is kept for the next call.
  double Normal();
  // Uniform integer in [0, n), n >= 1: floor(Uniform() * n).
  std::uint64_t Index(std::uint64_t n);
  std::uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

enum class Sampling {
  kUniform,       // "uniform": uniform in solid angle on Omega x Omega
  kCosine,        // "cosine": density ~ cos t_i cos t_o
  kGonio,         // "gonio": theta_i list x (theta_o x phi_o) grid, phi_i = 0
  kInPlane,       // "inplane": theta_i list x theta_o grid, phi_o in {0, pi}
  kHoled,         // "holed": the gonio grid with holes (max theta, beam hole)
  kFewIncidence,  // "few-incidence": few theta_i, dense random outgoing
  kScattered,     // "scattered": clustered random pairs (non-uniform density)
};
std::string ToString(Sampling sampling);
// Throws hsh::Error listing the valid names when `name` is not one.
Sampling SamplingFromString(const std::string& name);
std::vector<Sampling> AllSamplings();
// True for the samplers whose size is `count` (uniform, cosine,
// few-incidence, scattered); the grids are sized by their grid options.
bool UsesCount(Sampling sampling);

// Options of all samplers; each sampler reads only the fields listed.
// Angles in radians.
struct SamplingOptions {
  // uniform, cosine, few-incidence, scattered: number of pairs (>= 1).
  int count = 10000;
  // uniform, cosine, few-incidence, scattered: the random seed.
  std::uint64_t seed = 1;
  // gonio, inplane, holed: incidence polar angles (phi_i = 0), each in
  // [0, pi/2]. Default 0, 15, 30, 45, 60, 75 degrees.
  std::vector<double> theta_i = {0.0, hsh::kPi / 12, hsh::kPi / 6, hsh::kPi / 4, hsh::kPi / 3,
                                 5 * hsh::kPi / 12};
  // gonio, inplane, holed: theta_o takes the n_theta_o midpoints
  // (k + 1/2) (pi/2) / n_theta_o, k = 0..n_theta_o - 1 (>= 1).
  int n_theta_o = 18;
  // gonio, holed: phi_o takes 2 pi j / n_phi_o, j = 0..n_phi_o - 1 (>= 1).
  // (inplane uses phi_o = 0 and pi instead.)
  int n_phi_o = 36;
  // holed: pairs with theta_i or theta_o > max_theta are dropped (in (0, pi/2]).
  double max_theta = hsh::kPi / 3;
  // holed: pairs whose angle between u_o and the retro direction u_i is
  // < hole_radius are dropped (the detector blocking the beam; >= 0).
  double hole_radius = 5 * hsh::kPi / 180;
  // few-incidence: the incidence polar angles (phi_i = 0); `count` outgoing
  // directions uniform in solid angle are split evenly between them (the
  // first count % size ones get one more). Default 15, 30, 60 degrees.
  std::vector<double> few_theta_i = {hsh::kPi / 12, hsh::kPi / 6, hsh::kPi / 3};
  // scattered: the number of cluster centres (pairs uniform in solid angle,
  // >= 1) and the angular standard deviation of the isotropic Gaussian
  // offset of each direction around its centre (> 0). Each sample picks a
  // centre uniformly; an offset pushing a direction below the horizon is
  // mirrored back (z -> -z).
  int n_clusters = 12;
  double cluster_radius = 10 * hsh::kPi / 180;

  // False, with the reason in *why, when a field that `sampling` uses is out
  // of range.
  bool IsValid(Sampling sampling, std::string* why) const;
};

// The pairs of a sampler. Throws hsh::Error (the IsValid reason) when the
// options are invalid, or when holes leave no pair.
hsh::DirectionPairs Sample(Sampling sampling, const SamplingOptions& options);

// The building blocks (the grid samplers are deterministic).
hsh::Direction UniformHemisphere(Rng& rng);  // density 1 / (2 pi) per sr
hsh::Direction CosineHemisphere(Rng& rng);   // density cos t / pi per sr

}  // namespace hshfit
