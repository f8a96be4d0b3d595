// Quadrature on the hemisphere and on Omega x Omega: Gauss-Legendre in
// cos theta on [0, 1] times uniform phi (trapezoid, exact for trigonometric
// polynomials of degree < n_phi). Weights sum to 2 pi (hemisphere) and
// 4 pi^2 (Omega x Omega) and integrate with d omega = sin theta d theta d phi.
//
// A rule with n_theta nodes integrates polynomials in cos theta of degree
// <= 2 n_theta - 1 exactly: products of HSH or Zernike polar parts of orders
// n, p need n_theta >= (n + p + 2) / 2, and n_phi > m + m'.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hsh/direction.h"

namespace hsh {

// Gauss-Legendre nodes and weights on [a, b] (Golub-Welsch free Newton
// iteration on P_n, accurate to ~1e-15 for n <= 1000).
void GaussLegendre(int n, double a, double b, std::vector<double>* nodes, std::vector<double>* weights);

struct HemisphereQuadrature {
  std::vector<Direction> directions;
  Eigen::VectorXd weights;
};

HemisphereQuadrature MakeHemisphereQuadrature(int n_theta, int n_phi);

// Tensor product of two hemisphere rules: all (u_i, u_o) pairs.
struct PairQuadrature {
  DirectionPairs pairs;
  Eigen::VectorXd weights;
};
PairQuadrature MakePairQuadrature(const HemisphereQuadrature& in, const HemisphereQuadrature& out);

// A hemisphere rule exact for products of two single functions of order <= n.
HemisphereQuadrature ExactHemisphereQuadrature(int order);

}  // namespace hsh
