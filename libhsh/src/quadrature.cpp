#include "hsh/quadrature.h"

#include <cmath>

#include "hsh/error.h"

namespace hsh {

void GaussLegendre(int n, double a, double b, std::vector<double>* nodes, std::vector<double>* weights) {
  HSH_CHECK(n >= 1, "need at least one node");
  nodes->assign(n, 0.0);
  weights->assign(n, 0.0);
  const double half = 0.5 * (b - a), mid = 0.5 * (b + a);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // Initial guess (Tricomi), then Newton on P_n.
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) { p1 = x; p0 = 1.0; }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    // Final derivative at the converged node.
    double p0 = 1.0, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    if (n == 1) { p1 = x; p0 = 1.0; }
    dp = n * (x * p1 - p0) / (x * x - 1.0);
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    (*nodes)[i] = mid - half * x;
    (*nodes)[n - 1 - i] = mid + half * x;
    (*weights)[i] = (*weights)[n - 1 - i] = half * w;
  }
}

HemisphereQuadrature MakeHemisphereQuadrature(int n_theta, int n_phi) {
  HSH_CHECK(n_theta >= 1 && n_phi >= 1, "need n_theta, n_phi >= 1");
  std::vector<double> mu, wmu;
  GaussLegendre(n_theta, 0.0, 1.0, &mu, &wmu);  // mu = cos theta
  HemisphereQuadrature q;
  q.weights.resize(static_cast<Eigen::Index>(n_theta) * n_phi);
  Eigen::Index k = 0;
  for (int t = 0; t < n_theta; ++t) {
    for (int p = 0; p < n_phi; ++p, ++k) {
      q.directions.push_back({std::acos(mu[t]), 2 * kPi * (p + 0.5) / n_phi});
      q.weights[k] = wmu[t] * 2 * kPi / n_phi;
    }
  }
  return q;
}

PairQuadrature MakePairQuadrature(const HemisphereQuadrature& in, const HemisphereQuadrature& out) {
  PairQuadrature q;
  const Eigen::Index ni = in.directions.size(), no = out.directions.size();
  q.pairs.resize(ni * no);
  q.weights.resize(ni * no);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < ni; ++i) {
    for (Eigen::Index o = 0; o < no; ++o, ++k) {
      q.pairs.set(k, in.directions[i], out.directions[o]);
      q.weights[k] = in.weights[i] * out.weights[o];
    }
  }
  return q;
}

HemisphereQuadrature ExactHemisphereQuadrature(int order) {
  // Products of polar parts of order <= n are polynomials of degree <= 2n in
  // cos theta (GL exact with n + 1 nodes); azimuth products need > 2n points.
  return MakeHemisphereQuadrature(order + 1, 2 * order + 2);
}

}  // namespace hsh
