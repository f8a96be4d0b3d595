// The fitted quantity and its row weights: the one place where a fit, the
// cross-validation of model selection and the MPI fit turn measurements into
// least-squares targets.
//
// Target y_s (CONVENTIONS 3):
//   brdf          y_s = f_s                                  (sr^-1)
//   brdf-coscos   y_s = f_s cos theta_i cos theta_o
// Row weight w_s = 1 / sigma_y,s, the standard deviation of y_s:
//   sigma_y,s = sigma_s                               (target brdf)
//   sigma_y,s = sigma_s cos theta_i cos theta_o       (target brdf-coscos)
// where sigma_s is /samples/sigma converted to BRDF units (values stored as
// f cos theta_o carry sigma in those units: sigma_f = sigma / cos theta_o).
// Rows are weighted as w_s (B(u_s) c - y_s), so the objective is
// sum_s w_s^2 r_s^2 = sum_s r_s^2 / sigma_y,s^2.
#pragma once

#include <Eigen/Core>

#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

// y (S x C): the BRDF values of `data`, times cos theta_i cos theta_o for
// brdf-coscos.
Eigen::MatrixXd TargetValues(const Measurements& data, Target target);

// w (S): 1 / sigma_y from channel `channel`'s sigma (Measurements::Sigma:
// the one column when sigma has one); empty when `use_sigma` is false or the
// data carry no sigma (an unweighted fit).
Eigen::VectorXd TargetRowWeights(const Measurements& data, Target target, bool use_sigma, int channel = 0);

}  // namespace hshfit
