#include "hshfit/physical_checks.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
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

// A nanoflann result set that answers "is any point within the radius?"
// and stops the search at the first one: far grid points are pruned by the
// radius at once, near ones end at their first neighbour within it. A
// point at exactly the radius counts as within (as d2 > r^2 is "far").
struct AnyWithin {
  double bound;  // just above r^2: nanoflann accepts dist < worstDist()
  bool found = false;
  explicit AnyWithin(double r2) : bound(std::nextafter(r2, std::numeric_limits<double>::infinity())) {}
  size_t size() const { return found ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(double, unsigned int) {
    found = true;
    return false;  // done
  }
  double worstDist() const { return bound; }
};

// The grid and albedo values are linear in the coefficients, f = D c, with
// D fixed by the model's functions and target: D is computed once per basis
// and kept for the next model of the same basis (many fits of one basis:
// the texels of a texel set, CV folds), so that those fits pay a matrix
// product instead of basis evaluations. The albedo operator (incidences x
// K) is small and kept for the last kAlbedoCached bases; the grid design
// (grid points x K) only when at most kMaxCachedGrid doubles, for the last
// basis only.
constexpr size_t kAlbedoCached = 8;
constexpr double kMaxCachedGrid = 4e6;  // 32 MB

struct CheckOperators {
  hsh::Family family;
  int order = 0;
  double theta_h_warp = 1.0;
  Target target = Target::kBrdf;
  std::vector<hsh::BasisIndex> index;
  Eigen::MatrixXd albedo;       // incidences x K
  Eigen::MatrixXd grid_design;  // grid points x K, or empty (too large)

  bool Matches(const Model& m) const {
    return m.family == family && m.order == order && m.theta_h_warp == theta_h_warp && m.target == target &&
           m.index == index;
  }
};

std::mutex g_cache_mutex;
std::deque<std::shared_ptr<const CheckOperators>> g_cache;  // most recent first

std::shared_ptr<const CheckOperators> CachedOperators(const Model& model) {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  for (const auto& c : g_cache)
    if (c->Matches(model)) return c;
  return nullptr;
}

void Remember(std::shared_ptr<const CheckOperators> ops) {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  g_cache.push_front(std::move(ops));
  if (g_cache.size() > kAlbedoCached) g_cache.pop_back();
  // Only the newest entry keeps its grid design.
  for (size_t k = 1; k < g_cache.size(); ++k)
    if (g_cache[k]->grid_design.size()) {
      auto slim = std::make_shared<CheckOperators>(*g_cache[k]);
      slim->grid_design.resize(0, 0);
      g_cache[k] = std::move(slim);
    }
}

// The model's design at x with its target factor: f = D c (BRDF units).
Eigen::MatrixXd BrdfDesign(const Model& model, const hsh::DirectionPairs& x) {
  Eigen::MatrixXd d = ModelDesignMatrix(model, x);
  if (model.target == Target::kBrdfCosCos) d = CosCos(x).cwiseInverse().asDiagonal() * d;
  return d;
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
  // The log link is not linear in the coefficients: evaluated directly.
  const bool linear = model.link == Link::kIdentity;
  std::shared_ptr<const CheckOperators> ops = linear ? CachedOperators(model) : nullptr;
  const bool cached = ops != nullptr;
  std::shared_ptr<CheckOperators> made;
  if (!cached) {
    made = std::make_shared<CheckOperators>();
    made->family = model.family;
    made->order = model.order;
    made->theta_h_warp = model.theta_h_warp;
    made->target = model.target;
    made->index = model.index;
  }
  Eigen::MatrixXd f;
  if (cached && ops->grid_design.size()) {
    f = ops->grid_design * model.coefficients;
  } else if (linear && !cached && double(grid.size()) * model.n_coefficients() <= kMaxCachedGrid) {
    made->grid_design = BrdfDesign(model, grid);
    f = made->grid_design * model.coefficients;
  } else {
    f = PredictBrdf(model, grid);
  }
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
  const Eigen::Index nq = static_cast<Eigen::Index>(q.directions.size());
  Eigen::VectorXd wcos(nq);
  for (Eigen::Index j = 0; j < nq; ++j) wcos[j] = q.weights[j] * std::cos(q.directions[j].theta);
  // Albedo operator, row b = incidence b: sum_q wcos_q D(u_i^b, u_o^q), one
  // incidence's nq x K design at a time.
  Eigen::MatrixXd albedo;  // incidences x C
  if (!linear) {
    const Eigen::MatrixXd fa = PredictBrdf(model, ap);
    albedo.resize(Eigen::Index(n_in) * n_az, fa.cols());
    for (Eigen::Index b = 0; b < albedo.rows(); ++b) albedo.row(b) = wcos.transpose() * fa.middleRows(b * nq, nq);
  } else if (!cached) {
    const Eigen::Index nb = Eigen::Index(n_in) * n_az;
    made->albedo.resize(nb, model.n_coefficients());
    for (Eigen::Index b = 0; b < nb; ++b) {
      hsh::DirectionPairs block(nq);
      for (Eigen::Index j = 0; j < nq; ++j) block.set(j, ap.in(b * nq + j), ap.out(b * nq + j));
      made->albedo.row(b) = wcos.transpose() * BrdfDesign(model, block);
    }
    ops = made;
    Remember(made);
  }
  if (linear) albedo = ops->albedo * model.coefficients;
  r.albedo_max = -1e300;
  for (Eigen::Index b = 0; b < albedo.rows(); ++b) {
    for (Eigen::Index c = 0; c < albedo.cols(); ++c) {
      const double a = albedo(b, c);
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
    AnyWithin near(chord * chord);
    tree.findNeighbors(near, p.data(), nanoflann::SearchParams());
    if (!near.found) {
      ++far;
      far_max = std::max(far_max, f.row(s).cwiseAbs().maxCoeff());
    }
  }
  r.far_fraction = double(far) / double(grid.size());
  r.far_max_ratio = fmax > 0 ? far_max / fmax : 0.0;
  return r;
}

}  // namespace hshfit
