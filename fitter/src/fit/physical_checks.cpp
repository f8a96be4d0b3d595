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
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "internal/plausibility_set.h"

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
  return internal::BrdfRows([&](const hsh::DirectionPairs& y) { return ModelDesignMatrix(model, y); }, model.target, x);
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
  // The dense set of pairs where a plausible fit enforces f >= 0
  // (plausibility_set.h: theta up to 89.9 degrees here, grazing included).
  const hsh::DirectionPairs grid = internal::PlausibilityPairs(iso, internal::kCheckTopDeg);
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

  // Albedo by quadrature over u_o (plausibility_set.h: 32 Gauss-Legendre
  // nodes in cos theta_o x 56 / 112 azimuths graded toward the forward
  // direction) at the incidences where a plausible fit enforces it (theta_i up
  // to 89 degrees; 12 azimuths when anisotropic).
  const std::vector<hsh::Direction> incidences = internal::AlbedoIncidences(iso);
  // The operator evaluates one incidence's quadrature design at a time: the
  // model's basis is made once for all of them (ModelDesignMatrix makes and
  // checks it per call), and evaluated directly when the model's functions
  // are its leading ones (a pruned model goes through ModelDesignMatrix).
  const std::unique_ptr<hsh::Basis> own = linear && !cached ? model.MakeBasis() : nullptr;
  bool prefix = own && model.n_coefficients() <= own->size();
  for (int j = 0; prefix && j < model.n_coefficients(); ++j) prefix = own->index()[j] == model.index[j];
  const internal::DesignRows design = [&](const hsh::DirectionPairs& x) {
    if (!prefix) return ModelDesignMatrix(model, x);
    Eigen::MatrixXd A = BuildDesignMatrix(*own, x);
    if (A.cols() > model.n_coefficients()) A = Eigen::MatrixXd(A.leftCols(model.n_coefficients()));
    return A;
  };
  Eigen::MatrixXd albedo;  // incidences x C
  if (!linear) {
    // f itself (not linear in the coefficients): the operator of a one-column "design" f.
    const internal::DesignRows values = [&](const hsh::DirectionPairs& x) {
      Eigen::MatrixXd v = PredictBrdf(model, x);
      if (model.target != Target::kBrdf) v = TargetFactor(x, model.target).asDiagonal() * v;  // BrdfRows divides it again
      return v;
    };
    albedo = internal::AlbedoOperator(values, model.target, incidences, iso);
  } else if (!cached) {
    made->albedo = internal::AlbedoOperator(design, model.target, incidences, iso);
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
        r.albedo_max_theta_i = incidences[static_cast<size_t>(b)].theta;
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
  // The grid's queries on the worker threads (the tree is read-only; each
  // query's answer is its own, so the counts do not depend on the split).
  const int threads = RowBlockThreads(grid.size());
  std::vector<Eigen::Index> far_part(threads, 0);
  std::vector<double> far_max_part(threads, 0.0);
  ForEachRowBlock(grid.size(), 1024, [&](Eigen::Index r, Eigen::Index n, int t) {
    for (Eigen::Index s = r; s < r + n; ++s) {
      const auto p = Embed(grid.in(s), grid.out(s), iso);
      AnyWithin near(chord * chord);
      tree.findNeighbors(near, p.data(), nanoflann::SearchParams());
      if (!near.found) {
        ++far_part[t];
        far_max_part[t] = std::max(far_max_part[t], f.row(s).cwiseAbs().maxCoeff());
      }
    }
  });
  Eigen::Index far = 0;
  double far_max = 0;
  for (int t = 0; t < threads; ++t) {
    far += far_part[t];
    far_max = std::max(far_max, far_max_part[t]);
  }
  r.far_fraction = double(far) / double(grid.size());
  r.far_max_ratio = fmax > 0 ? far_max / fmax : 0.0;
  return r;
}

}  // namespace hshfit
