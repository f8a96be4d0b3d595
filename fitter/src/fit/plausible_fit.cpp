#include "internal/plausible_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <vector>

#include "hsh/angles.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "internal/basis_values.h"
#include "internal/least_distance.h"
#include "internal/plausibility_set.h"

namespace hshfit::internal {
namespace {

// A constraint counts as violated beyond this fraction of the scale of its
// quantity (the largest |g| over the pairs; max_albedo): far below the
// plausibility the checks ask for (min f >= -1e-4 max f) and far above the
// rounding of an LDP solution (~1e-13 relative).
constexpr double kViolation = 1e-7;
// Between the set's nodes (local minima, the verification set) a dip counts
// from this fraction on: 100 times below the checks' -1e-4, and loose enough
// that refining ever smaller dips between ever more constraints ends.
constexpr double kDipViolation = 1e-6;
// At most this many of the most violated constraints join per round (the
// worst ones cluster, so adding all of them would grow the LDP for little).
constexpr int kAddPerRound = 2000;
constexpr int kMaxRounds = 100;
// The pair design (pairs x K doubles) is held when at most this large (256 MB:
// 58 301 isotropic pairs x 504 coefficients, halfdiff-hsh 11, fit);
// otherwise it is re-evaluated in blocks at every round.
constexpr double kMaxHeldPairDesign = 3.2e7;
constexpr Eigen::Index kBlockRows = 8192;

// The model's values g = D c at the pairs in the target's units (f, or
// f cos theta_i cos theta_o: the same sign), for all columns of c; the
// design held, or built a block at a time.
class PairValues {
 public:
  // The design is held when at most kMaxHeldPairDesign doubles. The row
  // norms normalise the constraints taken from this set.
  PairValues(const DesignRows& design, const hsh::DirectionPairs& pairs, int K) : design_(design), pairs_(pairs) {
    if (double(pairs.size()) * K <= kMaxHeldPairDesign) held_ = design(pairs);
    norms_.resize(pairs.size());
    ForBlocks([&](Eigen::Index b, const Eigen::MatrixXd& D) { norms_.segment(b, D.rows()) = D.rowwise().norm(); });
  }
  Eigen::MatrixXd Values(const Eigen::MatrixXd& c) const {
    Eigen::MatrixXd v(pairs_.size(), c.cols());
    ForBlocks([&](Eigen::Index b, const Eigen::MatrixXd& D) { v.middleRows(b, D.rows()) = D * c; });
    return v;
  }
  Eigen::RowVectorXd Row(Eigen::Index k) const {
    if (held_.size()) return held_.row(k);
    hsh::DirectionPairs one(1);
    one.set(0, pairs_.in(k), pairs_.out(k));
    return design_(one).row(0);
  }
  const Eigen::VectorXd& norms() const { return norms_; }

 private:
  template <class F>
  void ForBlocks(const F& f) const {
    if (held_.size()) return f(0, held_);
    for (Eigen::Index b = 0; b < pairs_.size(); b += kBlockRows) {
      const Eigen::Index n = std::min(kBlockRows, pairs_.size() - b);
      hsh::DirectionPairs block(n);
      for (Eigen::Index k = 0; k < n; ++k) block.set(k, pairs_.in(b + k), pairs_.out(b + k));
      f(b, design_(block));
    }
  }
  const DesignRows& design_;
  const hsh::DirectionPairs& pairs_;
  Eigen::MatrixXd held_;
  Eigen::VectorXd norms_;
};

// One violated constraint n^T c >= h (rows normalised to |n| = 1): f >= 0
// at pair `index` of the set or at a local minimum (`local`, its row
// given), or albedo <= max_albedo at incidence `index`.
enum class Kind { kPair, kLocal, kAlbedo };

// A direction pair as a point of the search space: (theta_i, phi_i,
// theta_o, phi_o); isotropic families use phi_i = 0, phi_o = dphi in [0, pi].
using PairPoint = std::array<double, 4>;

struct Violation {
  double amount;  // normalised
  Eigen::Index index;
  Kind kind;
  Eigen::RowVectorXd row;  // kLocal: the design row (target units)
  PairPoint at{};          // kPair, kLocal: where
  int idle = 0;            // consecutive LDP solutions in which it was inactive
};

// A working constraint inactive in this many consecutive solutions leaves
// the working set (it may return if violated again). Dropping at once
// cycles (constraints leave and return); keeping all of them makes every
// LDP as large as everything ever added.
constexpr int kMaxIdle = 3;

// Local minima of g = D c near the start pairs, by compass search: each
// start tries +-r along every coordinate (theta_i, theta_o, and dphi, or
// phi_i and phi_o when anisotropic; thetas kept in [0, 90] degrees), moves
// to the best if it lowers g, else halves r; from r = 1.5 degrees down to
// below 0.03 degrees (the set's nodes are ~3 degrees apart: a dip between
// them is found to a small fraction of its width). All starts' trial
// points are evaluated in one batch per step.
std::vector<std::pair<PairPoint, double>> LocalMinima(const hsh::Basis& basis, const Eigen::VectorXd& c,
                                                      std::vector<PairPoint> starts, bool iso) {
  const int dims[4] = {0, 1, 2, 3};
  std::vector<int> axes = iso ? std::vector<int>{0, 2, 3} : std::vector<int>(dims, dims + 4);
  const size_t n = starts.size();
  std::vector<double> r(n, 1.5 * hsh::kDegree), g(n);
  auto to_pairs = [](const std::vector<PairPoint>& pts) {
    hsh::DirectionPairs x(static_cast<Eigen::Index>(pts.size()));
    for (size_t k = 0; k < pts.size(); ++k) x.set(static_cast<Eigen::Index>(k), {pts[k][0], pts[k][1]}, {pts[k][2], pts[k][3]});
    return x;
  };
  {
    const Eigen::VectorXd g0 = BasisValues(basis, to_pairs(starts), c);
    for (size_t k = 0; k < n; ++k) g[k] = g0[static_cast<Eigen::Index>(k)];
  }
  auto clamp = [&](PairPoint p, int axis) {
    if (axis == 0 || axis == 2) p[axis] = std::clamp(p[axis], 0.0, 0.5 * hsh::kPi);
    if (iso && axis == 3) p[axis] = std::clamp(p[axis], 0.0, hsh::kPi);
    return p;
  };
  for (int step = 0; step < 24; ++step) {
    std::vector<PairPoint> trial;
    std::vector<size_t> owner;
    for (size_t k = 0; k < n; ++k) {
      if (r[k] < 0.03 * hsh::kDegree) continue;
      for (int axis : axes)
        for (double sign : {-1.0, 1.0}) {
          PairPoint p = starts[k];
          p[axis] += sign * r[k];
          trial.push_back(clamp(p, axis));
          owner.push_back(k);
        }
    }
    if (trial.empty()) break;
    const Eigen::VectorXd gt = BasisValues(basis, to_pairs(trial), c);
    std::vector<double> best = g;
    std::vector<long> arg(n, -1);
    for (size_t t = 0; t < trial.size(); ++t)
      if (gt[static_cast<Eigen::Index>(t)] < best[owner[t]]) {
        best[owner[t]] = gt[static_cast<Eigen::Index>(t)];
        arg[owner[t]] = static_cast<long>(t);
      }
    for (size_t k = 0; k < n; ++k) {
      if (r[k] < 0.03 * hsh::kDegree) continue;
      if (arg[k] >= 0) {
        starts[k] = trial[static_cast<size_t>(arg[k])];
        g[k] = best[k];
      } else {
        r[k] *= 0.5;
      }
    }
  }
  std::vector<std::pair<PairPoint, double>> out;
  for (size_t k = 0; k < n; ++k) out.push_back({starts[k], g[k]});
  return out;
}

// Local searches start from the active constraints and from this many of
// the lowest pairs of the set (where the next dip is likeliest).
constexpr Eigen::Index kLowestStarts = 256;

}  // namespace

// What a solve keeps of the basis and target: the sets, their design (held
// or in blocks) and the albedo rows; and, per warm-start slot and channel,
// the active constraints of the last solve recorded there.
struct PlausibleSolver::Sets {
  Sets(const hsh::Basis& b, Target t, double max_albedo)
      : basis(b),
        target(t),
        iso(hsh::IsIsotropic(b.family())),
        design([this](const hsh::DirectionPairs& x) { return BuildDesignMatrix(basis, x); }),
        pairs(PlausibilityPairs(iso, kConstraintTopDeg)),
        incidences(AlbedoIncidences(iso)),
        values(design, pairs, static_cast<int>(b.size())),
        vpairs(VerificationPairs(iso)) {
    // Albedo rows r_b and bounds: a(u_i) <= max_albedo. For the cos-cos
    // target the row is cos theta_i a(u_i) = sum_q w_q g(u_i, u_q) with bound
    // cos theta_i max_albedo, which stays finite up to theta_i = 90 degrees:
    // the incidences then go on to 89.95 degrees (a cos-cos model whose g does
    // not vanish at the horizon has a(u_i) ~ 1 / cos theta_i; the bound there,
    // int g d omega_o <= 8.7e-4 max_albedo with g >= 0, removes that; not at
    // 90 itself, where the bound 0 with g >= 0 makes every constraint on the
    // horizon active at once, a degenerate LDP).
    albedo_at = incidences;
    const auto near_horizon = [&](std::initializer_list<double> degrees) {
      const int n_az = iso ? 1 : 12;
      for (double d : degrees)
        for (int a = 0; a < n_az; ++a) albedo_at.push_back({d * hsh::kDegree, 2 * hsh::kPi * a / n_az});
    };
    if (target == Target::kBrdfCosCos) {
      near_horizon({89.5, 89.8, 89.95});
      const DesignRows over_cos_o = [&](const hsh::DirectionPairs& x) {
        return Eigen::MatrixXd(x.theta_o.array().cos().inverse().matrix().asDiagonal() * design(x));
      };
      albedo = AlbedoOperator(over_cos_o, Target::kBrdf, albedo_at, iso);  // sum_q w_q cos_q (g / cos_q)
      albedo_bound.resize(static_cast<Eigen::Index>(albedo_at.size()));
      for (size_t b = 0; b < albedo_at.size(); ++b)
        albedo_bound[static_cast<Eigen::Index>(b)] = max_albedo * std::max(0.0, std::cos(albedo_at[b].theta));
    } else {
      // brdf and brdf-coscos-soft: f = y / k is finite up to the horizon, so
      // the albedo row is, too; brdf-coscos-soft's is checked there as well
      // (89.5 degrees on, the fitted y is not tied to the horizon: its bound
      // is that of a(u_i), not of int g d omega_o -> 0 as for brdf-coscos).
      if (target == Target::kBrdfCosCosSoft) near_horizon({89.5, 89.8, 90.0});
      albedo = AlbedoOperator(design, target, albedo_at, iso);
      albedo_bound = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(albedo_at.size()), max_albedo);
    }
    albedo_norms = albedo.rowwise().norm();
  }
  const hsh::Basis& basis;
  const Target target;
  const bool iso;
  const DesignRows design;
  const hsh::DirectionPairs pairs;
  const std::vector<hsh::Direction> incidences;
  const PairValues values;
  const hsh::DirectionPairs vpairs;  // evaluated a cache-sized block at a time (BasisValues)
  std::vector<hsh::Direction> albedo_at;
  Eigen::MatrixXd albedo;
  Eigen::VectorXd albedo_bound, albedo_norms;
  std::map<int, std::vector<std::vector<Violation>>> active;  // per slot, per channel
  mutable std::mutex active_mutex;                            // guards `active` only
};

PlausibleSolver::PlausibleSolver(const hsh::Basis& basis, Target target, double max_albedo)
    : max_albedo_(max_albedo) {
  HSH_CHECK(max_albedo > 0, "plausible fit: max_albedo must be positive");
  sets_ = std::make_unique<Sets>(basis, target, max_albedo);
}

PlausibleSolver::~PlausibleSolver() = default;

bool PlausibleSolver::Has(int slot) const {
  const std::lock_guard<std::mutex> lock(sets_->active_mutex);
  return sets_->active.count(slot) > 0;
}

bool PlausibleSolver::Serves(const hsh::Basis& basis, Target target, double max_albedo) const {
  const hsh::Basis& b = sets_->basis;
  return sets_->target == target && max_albedo_ == max_albedo && b.family() == basis.family() &&
         b.theta_h_warp() == basis.theta_h_warp() && b.index() == basis.index();
}

PlausibleFit PlausibleSolver::Constrain(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, double yy,
                                        Eigen::MatrixXd* coefficients, WarmStart warm) {
  Sets& S = *sets_;
  const Eigen::Index K = G.rows();
  HSH_CHECK(G.cols() == K && penalty.size() == K && coefficients->rows() == K && S.basis.size() == K,
            "plausible fit: sizes of the normal matrix, penalty, basis and coefficients differ");
  const double max_albedo = max_albedo_;
  PlausibleFit rep;
  rep.applied = true;
  rep.max_albedo = max_albedo;
  const bool iso = S.iso;
  const DesignRows& design = S.design;
  const hsh::DirectionPairs& pairs = S.pairs;
  const std::vector<hsh::Direction>& incidences = S.incidences;
  rep.n_pairs = static_cast<int>(pairs.size());
  rep.n_incidences = static_cast<int>(incidences.size());
  const PairValues& values = S.values;
  const hsh::DirectionPairs& vpairs = S.vpairs;
  const Target target = S.target;
  const std::vector<hsh::Direction>& albedo_at = S.albedo_at;
  const Eigen::MatrixXd& albedo = S.albedo;
  const Eigen::VectorXd& albedo_bound = S.albedo_bound;
  const Eigen::VectorXd& albedo_norms = S.albedo_norms;
  std::vector<std::vector<Violation>> carried;  // the warm start, per channel
  {
    const std::lock_guard<std::mutex> lock(S.active_mutex);
    if (const auto it = S.active.find(warm.from); it != S.active.end()) carried = it->second;
  }
  if (carried.size() != static_cast<size_t>(coefficients->cols())) carried.assign(coefficients->cols(), {});
  std::vector<std::vector<Violation>> recorded(coefficients->cols());

  // R^T R = N = G + D: N = L L^T, R = L^T. A singular N (no penalty, a
  // rank-deficient design) gets a ridge of 1e-12 of its largest diagonal:
  // the objective then still decides every direction the data determine.
  Eigen::MatrixXd N = G;
  N.diagonal() += penalty;
  Eigen::LLT<Eigen::MatrixXd> llt(N);
  const double dmax = N.diagonal().maxCoeff();
  auto singular = [&] {
    if (llt.info() != Eigen::Success) return true;
    const Eigen::VectorXd d = llt.matrixLLT().diagonal();
    return !(d.cwiseAbs2().minCoeff() > 1e-14 * dmax);
  };
  if (singular()) {
    rep.ridge = 1e-12 * dmax;
    N.diagonal().array() += rep.ridge;
    llt.compute(N);
    if (llt.info() != Eigen::Success) throw hsh::Error("plausible fit: the normal matrix is not positive semi-definite");
  }
  const auto L = llt.matrixL();

  const Eigen::MatrixXd f0 = values.Values(*coefficients);
  const Eigen::MatrixXd a0 = albedo * *coefficients;
  rep.unconstrained_min = f0.minCoeff();
  {  // in albedo units, at the checks' incidences (below the horizon rows)
    Eigen::MatrixXd a = a0.topRows(static_cast<Eigen::Index>(incidences.size()));
    if (target == Target::kBrdfCosCos)
      for (Eigen::Index b = 0; b < a.rows(); ++b) a.row(b) /= std::cos(incidences[static_cast<size_t>(b)].theta);
    rep.unconstrained_albedo_max = a.maxCoeff();
  }
  double increase = 0;
  for (Eigen::Index ch = 0; ch < coefficients->cols(); ++ch) {
    const Eigen::VectorXd c0 = coefficients->col(ch);
    const double fscale = std::max(f0.col(ch).cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    Eigen::VectorXd c = c0;
    std::vector<char> in_pairs(pairs.size(), 0), in_albedo(albedo_at.size(), 0);
    std::vector<Violation> working;
    Eigen::MatrixXd Et(K, 0);  // columns L^-1 n_j
    Eigen::VectorXd fv(0);     // h_j - n_j^T c0
    Eigen::VectorXd multipliers;
    int round = 0;
    std::vector<PairPoint> active_points;  // of the last solution
    const size_t n_carried = std::min<size_t>(carried[ch].size(), kAddPerRound);
    for (; round < kMaxRounds; ++round) {
      const Eigen::VectorXd f = round == 0 ? Eigen::VectorXd(f0.col(ch)) : Eigen::VectorXd(values.Values(c));
      const Eigen::VectorXd a = albedo * c;
      // Round 0 starts from the last solve's active constraints (a fold of
      // the same fit, another lambda: the active set changes little), so
      // that the rounds only find what changed. They are constraints of the
      // problem, active or not, so the optimum is the same.
      std::vector<Violation> v = round == 0 ? carried[ch] : std::vector<Violation>{};
      for (Violation& x : v) {
        x.idle = 0;
        x.amount = std::numeric_limits<double>::infinity();  // before any found now (kAddPerRound)
        if (x.kind == Kind::kPair) in_pairs[x.index] = 1;
        if (x.kind == Kind::kAlbedo) in_albedo[x.index] = 1;
      }
      for (Eigen::Index k = 0; k < f.size(); ++k)
        if (f[k] < -kViolation * fscale && !in_pairs[k] && values.norms()[k] > 0)
          v.push_back({-f[k] / values.norms()[k], k, Kind::kPair, {},
                       {pairs.theta_i[k], pairs.phi_i[k], pairs.theta_o[k], pairs.phi_o[k]}});
      for (Eigen::Index b = 0; b < a.size(); ++b)
        if (a[b] > albedo_bound[b] + kViolation * max_albedo && !in_albedo[b] && albedo_norms[b] > 0)
          v.push_back({(a[b] - albedo_bound[b]) / albedo_norms[b], b, Kind::kAlbedo, {}, {}});
      {
        // Dips between the set's nodes, near the active constraints and the
        // lowest pairs: every round, not only once the set is satisfied (a
        // round that adds both needs no round of its own for the dips; 51
        // rounds became 13 on a sharp lobe's halfdiff-hsh 10).
        std::vector<PairPoint> starts = active_points;
        std::vector<Eigen::Index> order(static_cast<size_t>(f.size()));
        std::iota(order.begin(), order.end(), 0);
        const Eigen::Index n_low = std::min<Eigen::Index>(kLowestStarts, f.size());
        std::partial_sort(order.begin(), order.begin() + n_low, order.end(),
                          [&](Eigen::Index x, Eigen::Index y) { return f[x] < f[y]; });
        for (Eigen::Index k = 0; k < n_low; ++k) {
          const Eigen::Index i = order[static_cast<size_t>(k)];
          starts.push_back({pairs.theta_i[i], pairs.phi_i[i], pairs.theta_o[i], pairs.phi_o[i]});
        }
        auto add_local = [&](const std::vector<std::pair<PairPoint, double>>& found) {
          for (const auto& [p, g] : found) {
            if (!(g < -kDipViolation * fscale)) continue;
            hsh::DirectionPairs one(1);
            one.set(0, {p[0], p[1]}, {p[2], p[3]});
            const Eigen::RowVectorXd row = design(one).row(0);
            const double norm = row.norm();
            if (norm > 0) v.push_back({-g / norm, -1, Kind::kLocal, row, p});
          }
        };
        add_local(LocalMinima(S.basis, c, starts, iso));
        if (v.empty()) {
          // Last, the verification set, and local searches from its lowest pairs.
          const Eigen::VectorXd fv_all = BasisValues(S.basis, vpairs, c);
          std::vector<Eigen::Index> vo(static_cast<size_t>(fv_all.size()));
          std::iota(vo.begin(), vo.end(), 0);
          const Eigen::Index n_low_v = std::min<Eigen::Index>(kLowestStarts, fv_all.size());
          std::partial_sort(vo.begin(), vo.begin() + n_low_v, vo.end(),
                            [&](Eigen::Index x, Eigen::Index y) { return fv_all[x] < fv_all[y]; });
          std::vector<std::pair<PairPoint, double>> low;
          std::vector<PairPoint> vstarts;
          for (Eigen::Index k = 0; k < n_low_v; ++k) {
            const Eigen::Index i = vo[static_cast<size_t>(k)];
            const PairPoint p{vpairs.theta_i[i], vpairs.phi_i[i], vpairs.theta_o[i], vpairs.phi_o[i]};
            low.push_back({p, fv_all[i]});
            vstarts.push_back(p);
          }
          add_local(low);
          add_local(LocalMinima(S.basis, c, vstarts, iso));
        }
        if (v.empty()) break;
      }
      const size_t n_add = std::min<size_t>(v.size(), kAddPerRound);
      std::partial_sort(v.begin(), v.begin() + n_add, v.end(),
                        [](const Violation& x, const Violation& y) { return x.amount > y.amount; });
      const Eigen::Index m0 = Et.cols();
      Et.conservativeResize(K, m0 + static_cast<Eigen::Index>(n_add));
      fv.conservativeResize(m0 + static_cast<Eigen::Index>(n_add));
      for (size_t j = 0; j < n_add; ++j) {
        Violation& x = v[j];
        Eigen::VectorXd n;
        double h = 0;
        if (x.kind == Kind::kAlbedo) {  // -a_b c >= -max_albedo
          n = -albedo.row(x.index).transpose() / albedo_norms[x.index];
          h = -albedo_bound[x.index] / albedo_norms[x.index];
          in_albedo[x.index] = 1;
        } else if (x.kind == Kind::kPair) {  // g_k c >= 0
          n = values.Row(x.index).transpose() / values.norms()[x.index];
          in_pairs[x.index] = 1;
        } else {
          n = x.row.transpose() / x.row.norm();
        }
        const Eigen::Index col = m0 + static_cast<Eigen::Index>(j);
        Et.col(col) = L.solve(n);
        fv[col] = h - n.dot(c0);
        working.push_back(std::move(x));
      }
      // Warm start from the last solution's active constraints (the
      // working set keeps them first, in order; in round 0, the last
      // solve's, which sort first).
      std::vector<Eigen::Index> start;
      for (Eigen::Index j = 0; j < multipliers.size(); ++j)
        if (multipliers[j] > 0) start.push_back(j);
      if (round == 0)
        for (size_t j = 0; j < n_carried; ++j) start.push_back(static_cast<Eigen::Index>(j));
      const LeastDistanceResult ldp = LeastDistance(Et.transpose(), fv, start);
      if (!ldp.feasible || !ldp.converged)
        throw hsh::Error(std::string("plausible fit: the constrained least-squares problem ") +
                         (ldp.feasible ? "did not converge" : "found its constraints incompatible (rounding)") + " (" +
                         std::to_string(Et.cols()) + " constraints)");
      c = c0 + L.transpose().solve(ldp.z);
      multipliers = ldp.multipliers;
      // Constraints idle for kMaxIdle solutions leave the working set: the
      // LDP stays about the size of the active set plus a few rounds' additions.
      {
        Eigen::Index keep = 0;
        for (Eigen::Index j = 0; j < multipliers.size(); ++j) {
          Violation& x = working[static_cast<size_t>(j)];
          x.idle = multipliers[j] > 0 ? 0 : x.idle + 1;
          if (x.idle < kMaxIdle) {
            Et.col(keep) = Et.col(j);
            fv[keep] = fv[j];
            multipliers[keep] = multipliers[j];
            working[static_cast<size_t>(keep)] = std::move(x);
            ++keep;
          } else if (x.kind == Kind::kPair) {
            in_pairs[x.index] = 0;
          } else if (x.kind == Kind::kAlbedo) {
            in_albedo[x.index] = 0;
          }
        }
        Et.conservativeResize(K, keep);
        fv.conservativeResize(keep);
        multipliers.conservativeResize(keep);
        working.resize(static_cast<size_t>(keep));
      }
      active_points.clear();
      for (Eigen::Index j = 0; j < multipliers.size(); ++j)
        if (multipliers[j] > 0 && working[static_cast<size_t>(j)].kind != Kind::kAlbedo)
          active_points.push_back(working[static_cast<size_t>(j)].at);
    }
    if (round == kMaxRounds) {
      // Not converged (the generation can cycle between dips it removes and
      // dips it creates): the last solution, with how far it is from
      // plausible on the set, reported rather than thrown away.
      const Eigen::VectorXd f = values.Values(c);
      const Eigen::VectorXd a = albedo * c;
      double worst = std::max(0.0, -f.minCoeff() / fscale);
      for (Eigen::Index b = 0; b < a.size(); ++b) worst = std::max(worst, (a[b] - albedo_bound[b]) / max_albedo);
      rep.unconverged_violation = std::max(rep.unconverged_violation, worst);
      rep.converged = false;
    }
    rep.rounds = std::max(rep.rounds, round);
    for (Eigen::Index j = 0; j < multipliers.size(); ++j)
      if (multipliers[j] > 0) recorded[ch].push_back(working[static_cast<size_t>(j)]);
    for (Eigen::Index j = 0; j < multipliers.size(); ++j)
      if (multipliers[j] > 0) (working[j].kind == Kind::kAlbedo ? rep.active_albedo : rep.active_nonnegative) += 1;
    const Eigen::VectorXd dz = L.transpose() * (c - c0);
    increase += dz.squaredNorm();
    coefficients->col(ch) = c;
  }
  rep.objective_increase = increase / std::max(yy, std::numeric_limits<double>::min());
  {
    const std::lock_guard<std::mutex> lock(S.active_mutex);
    S.active[warm.to] = std::move(recorded);
  }
  return rep;
}

PlausibleFit ConstrainToPlausible(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const hsh::Basis& basis,
                                  Target target, double max_albedo, double yy, Eigen::MatrixXd* coefficients) {
  return PlausibleSolver(basis, target, max_albedo).Constrain(G, penalty, yy, coefficients);
}

}  // namespace hshfit::internal
