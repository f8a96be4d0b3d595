// Physical plausibility of a fitted model, reported and never "fixed":
// - the minimum BRDF value over a dense grid of Omega x Omega (negative lobes);
// - the directional albedo a(u_i) = int f(u_i, u_o) cos theta_o d omega_o,
//   maximum over incidence (<= 1 expected for a passive surface);
// - coverage: the part of the grid farther than `far_angle` from every
//   sample (angular distance max(angle(u_i, u_i'), angle(u_o, u_o')), with the
//   azimuths rotated to phi_i = 0 and |dphi| for isotropic families), and the
//   largest |f| found there relative to the largest measured value.
#pragma once

#include <Eigen/Core>
#include <string>

#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

struct PhysicalCheck {
  double min_value = 0;           // over the grid, all channels
  double min_theta_i = 0, min_theta_o = 0, min_dphi = 0;
  double negative_fraction = 0;   // of grid points with f < 0
  double albedo_max = 0;
  double albedo_max_theta_i = 0;
  double far_fraction = 0;        // of grid points far from every sample
  double far_max_ratio = 0;       // max |f| there / max |measured f|
  double far_angle = 0;
};

PhysicalCheck CheckPhysics(const Model& model, const Measurements& data, double far_angle_deg = 15.0);

// The coverage check uses every k-th sample (rows 0, k, 2k, ...) with
// k = CoverageStride(S), at most 200k samples; these and the largest
// measured |f| are all the checks need of the data.
Eigen::Index CoverageStride(Eigen::Index n_samples);
// The same checks from those coverage samples and that largest |f| (for
// samples spread over several processes).
PhysicalCheck CheckPhysics(const Model& model, const hsh::DirectionPairs& coverage, double max_abs_value,
                           double far_angle_deg = 15.0);

}  // namespace hshfit
