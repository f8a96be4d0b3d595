// The fitted quantity and its row weights: the one place where a fit, the
// cross-validation of model selection and the MPI fit turn measurements into
// least-squares targets.
//
// Target y_s = k_s f_s (CONVENTIONS 3; the factor k of model.h, Target):
//   brdf              k_s = 1                                  (y in sr^-1)
//   brdf-coscos       k_s = cos theta_i cos theta_o
//   brdf-coscos-soft  k_s = sqrt(cos^2 theta_i + eps^2) sqrt(cos^2 theta_o + eps^2)
// Row weight w_s = 1 / sigma_y,s, the standard deviation of y_s:
//   sigma_y,s = k_s sigma_s
// where sigma_s is /samples/sigma converted to BRDF units (values stored as
// f cos theta_o carry sigma in those units: sigma_f = sigma / cos theta_o).
// Rows are weighted as w_s (B(u_s) c - y_s), so the objective is
// sum_s w_s^2 r_s^2 = sum_s r_s^2 / sigma_y,s^2.
#pragma once

#include <Eigen/Core>

#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

// y (S x C): the BRDF values of `data` times the target factor k.
Eigen::MatrixXd TargetValues(const Measurements& data, Target target);

// w (S): 1 / sigma_y from channel `channel`'s sigma (Measurements::Sigma:
// the one column when sigma has one); empty when `use_sigma` is false or the
// data carry no sigma (an unweighted fit).
Eigen::VectorXd TargetRowWeights(const Measurements& data, Target target, bool use_sigma, int channel = 0);

}  // namespace hshfit
