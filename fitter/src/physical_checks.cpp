#include "hshfit/physical_checks.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hsh/quadrature.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {
namespace {

// Sample geometries as 6-vectors (u_i, u_o), with their Helmholtz swaps.
struct PairCloud {
  std::vector<std::array<double, 6>> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

std::array<double, 6> Embed(hsh::Direction in, hsh::Direction out, bool isotropic) {
  if (isotropic) {  // rotate to phi_i = 0 and fold dphi -> |dphi|
    double d = std::remainder(out.phi - in.phi, 2 * hsh::kPi);
    out.phi = std::abs(d);
    in.phi = 0;
  }
  const Eigen::Vector3d a = hsh::ToCartesian(in), b = hsh::ToCartesian(out);
  return {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()};
}

}  // namespace

// At most kMaxCoverageSamples samples (an even stride) enter the coverage
// tree: the coverage question is answered at 15 degrees, far coarser than
// the spacing of that many samples, and the tree stays bounded in memory.
constexpr Eigen::Index kMaxCoverageSamples = 200000;

Eigen::Index CoverageStride(Eigen::Index n_samples) {
  return std::max<Eigen::Index>(1, (n_samples + kMaxCoverageSamples - 1) / kMaxCoverageSamples);
}

PhysicalCheck CheckPhysics(const Model& model, const Measurements& data, double far_angle_deg) {
  const Eigen::Index stride = CoverageStride(data.size());
  hsh::DirectionPairs coverage((data.size() + stride - 1) / stride);
  for (Eigen::Index s = 0, k = 0; s < data.size(); s += stride, ++k) coverage.set(k, data.x.in(s), data.x.out(s));
  return CheckPhysics(model, coverage, data.BrdfValues().cwiseAbs().maxCoeff(), far_angle_deg);
}

PhysicalCheck CheckPhysics(const Model& model, const hsh::DirectionPairs& coverage, double max_abs_value,
                           double far_angle_deg) {
  PhysicalCheck r;
  r.far_angle = far_angle_deg;
  const bool iso = hsh::IsIsotropic(model.family);
  const double deg = hsh::kPi / 180;
  // Dense grid: theta in [0, 89] degrees; isotropic: dphi in [0, pi];
  // anisotropic: phi_i and phi_o over [0, 2 pi).
  hsh::DirectionPairs grid;
  {
    const int nt = iso ? 24 : 12;
    std::vector<double> th(nt);
    for (int k = 0; k < nt; ++k) th[k] = 89.0 * deg * k / (nt - 1);
    std::vector<std::pair<hsh::Direction, hsh::Direction>> g;
    if (iso) {
      for (double ti : th)
        for (double to : th)
          for (int k = 0; k <= 24; ++k) g.push_back({{ti, 0.0}, {to, hsh::kPi * k / 24}});
    } else {
      for (double ti : th)
        for (int a = 0; a < 8; ++a)
          for (double to : th)
            for (int b = 0; b < 16; ++b) g.push_back({{ti, 2 * hsh::kPi * a / 8}, {to, 2 * hsh::kPi * b / 16}});
    }
    grid.resize(static_cast<Eigen::Index>(g.size()));
    for (size_t k = 0; k < g.size(); ++k) grid.set(k, g[k].first, g[k].second);
  }
  const Eigen::MatrixXd f = PredictBrdf(model, grid);
  Eigen::Index arg_r = 0, arg_c = 0;
  r.min_value = f.minCoeff(&arg_r, &arg_c);
  r.min_theta_i = grid.theta_i[arg_r];
  r.min_theta_o = grid.theta_o[arg_r];
  r.min_dphi = grid.phi_o[arg_r] - grid.phi_i[arg_r];
  r.negative_fraction = double((f.array() < 0).count()) / double(f.size());

  // Albedo by quadrature over u_o (Gauss-Legendre 32 x 64), for theta_i up
  // to 85 degrees (and 8 azimuths when anisotropic).
  const auto q = hsh::MakeHemisphereQuadrature(32, 64);
  const int n_in = 18, n_az = iso ? 1 : 8;
  hsh::DirectionPairs ap(static_cast<Eigen::Index>(n_in) * n_az * q.directions.size());
  Eigen::Index k = 0;
  for (int t = 0; t < n_in; ++t)
    for (int a = 0; a < n_az; ++a)
      for (const auto& d : q.directions) ap.set(k++, {85.0 * deg * t / (n_in - 1), 2 * hsh::kPi * a / n_az}, d);
  const Eigen::MatrixXd fa = PredictBrdf(model, ap);
  const Eigen::Index nq = static_cast<Eigen::Index>(q.directions.size());
  Eigen::VectorXd wcos(nq);
  for (Eigen::Index j = 0; j < nq; ++j) wcos[j] = q.weights[j] * std::cos(q.directions[j].theta);
  r.albedo_max = -1e300;
  for (Eigen::Index b = 0; b < Eigen::Index(n_in) * n_az; ++b) {
    for (Eigen::Index c = 0; c < fa.cols(); ++c) {
      const double a = fa.col(c).segment(b * nq, nq).dot(wcos);
      if (a > r.albedo_max) {
        r.albedo_max = a;
        r.albedo_max_theta_i = ap.theta_i[b * nq];
      }
    }
  }

  // Coverage: nearest sample (or swapped sample) in combined chord distance.
  PairCloud cloud;
  cloud.pts.reserve(static_cast<size_t>(2 * coverage.size()));
  for (Eigen::Index s = 0; s < coverage.size(); ++s) {
    cloud.pts.push_back(Embed(coverage.in(s), coverage.out(s), iso));
    cloud.pts.push_back(Embed(coverage.out(s), coverage.in(s), iso));
  }
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PairCloud>, PairCloud, 6>;
  Tree tree(6, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const double chord = 2 * std::sin(0.5 * far_angle_deg * deg);
  const double fmax = max_abs_value;
  Eigen::Index far = 0;
  double far_max = 0;
  for (Eigen::Index s = 0; s < grid.size(); ++s) {
    const auto p = Embed(grid.in(s), grid.out(s), iso);
    unsigned int idx;
    double d2;
    tree.knnSearch(p.data(), 1, &idx, &d2);
    if (d2 > chord * chord) {
      ++far;
      far_max = std::max(far_max, f.row(s).cwiseAbs().maxCoeff());
    }
  }
  r.far_fraction = double(far) / double(grid.size());
  r.far_max_ratio = fmax > 0 ? far_max / fmax : 0.0;
  return r;
}

}  // namespace hshfit
