#include "hshfit/model_selection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"

namespace hshfit {
namespace {

// Stop raising the order once this many consecutive orders failed to beat
// the best score of the family: the one-SE rule will not pick them, and the
// CV curve of a nested family is unimodal up to noise.
constexpr int kPatience = 3;
// Relative lambda grid (times trace(G)/(S trace(R)) of the order's
// problem), with lambda = 0 in front.
const std::vector<double>& RelativeLambdas() {
  static const std::vector<double> g = [] {
    std::vector<double> v = {0.0};
    for (double l : LogSpace(1e-9, 1e1, 11)) v.push_back(l);
    return v;
  }();
  return g;
}

struct FoldData {
  std::vector<Eigen::Index> rows;
  Eigen::MatrixXd G, B;
  Eigen::VectorXd yy;
};

}  // namespace

AutoReport SelectModel(const Measurements& data, const AutoOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AutoReport rep;
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  std::vector<hsh::Family> families = options.families.empty() ? hsh::AllFamilies() : options.families;

  // Folds.
  int n_groups = 0;
  (void)IncidenceGroups(data.x, false, &n_groups);
  rep.n_incidences = n_groups;
  std::vector<int> fold;
  if (n_groups >= 2 && n_groups <= 30) {
    rep.fold_kind = FoldKind::kIncidence;
    fold = MakeFolds(data.x, FoldKind::kIncidence, options.max_folds, false, options.seed, &rep.n_folds);
    rep.fold_reason = std::to_string(n_groups) + " distinct incidence directions (<= 30): folds grouped by incidence" +
                      (n_groups <= options.max_folds ? " (leave-one-incidence-out)" : "") +
                      ", so the score measures prediction between measured incidences";
  } else {
    rep.fold_kind = FoldKind::kRandom;
    fold = MakeFolds(data.x, FoldKind::kRandom, 5, false, options.seed, &rep.n_folds);
    rep.fold_reason = std::to_string(n_groups) + " distinct incidence directions: random 5-fold";
  }
  std::vector<FoldData> folds(rep.n_folds);
  for (Eigen::Index s = 0; s < S; ++s) folds[fold[s]].rows.push_back(s);

  const Eigen::MatrixXd f = data.BrdfValues();
  const double floor = 0.01 * f.cwiseAbs().mean();
  Eigen::MatrixXd inv_d = f.cwiseAbs().cwiseMax(std::max(floor, 1e-300)).cwiseInverse();
  for (Eigen::Index s = 0; s < S; ++s) {
    if (data.x.theta_i[s] > options.score_max_theta || data.x.theta_o[s] > options.score_max_theta) {
      inv_d.row(s).setZero();  // outside the score domain
    } else {
      ++rep.n_scored;
    }
  }
  if (rep.n_scored == 0) throw hsh::Error("model selection: no sample inside the score domain (theta <= max)");
  std::vector<Eigen::Index> fold_scored(rep.n_folds, 0);
  for (Eigen::Index s = 0; s < S; ++s)
    if (inv_d(s, 0) > 0) ++fold_scored[fold[s]];
  const bool weighted = options.use_sigma && data.sigma.size() > 0;
  const Eigen::VectorXd cc = CosCos(data.x);
  const int cap = static_cast<int>(std::min<Eigen::Index>(options.max_coefficients, std::max<Eigen::Index>(S / 4, 1)));

  for (hsh::Family family : families) {
    int n_max = -1;
    for (int n = 0; n <= options.max_order; ++n) {
      if (hsh::BasisSize(family, n) > cap) break;
      n_max = n;
    }
    if (n_max < 0) continue;
    const auto basis = hsh::MakeBasis(family, n_max);
    for (Target target : options.targets) {
      const Eigen::MatrixXd Y = TargetValues(data, target);
      Eigen::VectorXd w;  // 1 / sigma in target units
      if (weighted) {
        w = data.sigma.col(0).cwiseInverse();
        if (target == Target::kBrdfCosCos) w = w.cwiseQuotient(cc);
        if (data.quantity == Quantity::kBrdfCos)
          for (Eigen::Index s = 0; s < S; ++s) w[s] *= std::cos(data.x.theta_o[s]);
      }
      const Eigen::MatrixXd A = BuildDesignMatrix(*basis, data.x, w);
      const Eigen::MatrixXd Yw = weighted ? Eigen::MatrixXd(w.asDiagonal() * Y) : Y;
      const int P = basis->size();
      Eigen::MatrixXd G = Eigen::MatrixXd::Zero(P, P), B = Eigen::MatrixXd::Zero(P, C);
      Eigen::VectorXd yy = Eigen::VectorXd::Zero(C);
      std::vector<Eigen::MatrixXd> Af(rep.n_folds), Yf(rep.n_folds);
      for (auto& fd : folds) {
        const Eigen::Index n = static_cast<Eigen::Index>(fd.rows.size());
        Eigen::MatrixXd a(n, P), y(n, C);
        for (Eigen::Index k = 0; k < n; ++k) {
          a.row(k) = A.row(fd.rows[k]);
          y.row(k) = Yw.row(fd.rows[k]);
        }
        fd.G = Eigen::MatrixXd::Zero(P, P);
        fd.G.selfadjointView<Eigen::Lower>().rankUpdate(a.transpose());
        fd.G.triangularView<Eigen::StrictlyUpper>() = fd.G.transpose();
        fd.B = a.transpose() * y;
        fd.yy = y.colwise().squaredNorm().transpose();
        G += fd.G;
        B += fd.B;
        yy += fd.yy;
        Af[&fd - folds.data()] = std::move(a);
      }
      double family_best = std::numeric_limits<double>::infinity();
      int misses = 0;
      for (int order = 0; order <= n_max && misses < kPatience; ++order) {
        const int Pn = basis->size_at_order(order);
        const std::vector<hsh::BasisIndex> idx(basis->index().begin(), basis->index().begin() + Pn);
        const Eigen::VectorXd R = PenaltyWeights(idx, Regulariser::kSmoothness);
        const double base = R.sum() > 0 ? G.topLeftCorner(Pn, Pn).trace() / (double(S) * R.sum()) : 1.0;
        const auto& rel = RelativeLambdas();
        const size_t L = (R.sum() > 0) ? rel.size() : 1;  // order 0: nothing to penalise
        std::vector<std::vector<double>> err(L, std::vector<double>(rep.n_folds, 0.0));
        for (int k = 0; k < rep.n_folds; ++k) {
          const FoldData& fd = folds[k];
          const Eigen::Index n_train = S - static_cast<Eigen::Index>(fd.rows.size());
          const RegularisationPath path(G.topLeftCorner(Pn, Pn) - fd.G.topLeftCorner(Pn, Pn),
                                        B.topRows(Pn) - fd.B.topRows(Pn), yy - fd.yy, R, n_train);
          for (size_t l = 0; l < L; ++l) {
            const Eigen::MatrixXd c = path.Solve(rel[l] * base * double(n_train));
            Eigen::MatrixXd pred = Af[k].leftCols(Pn) * c;  // weighted target units
            double e = 0;
            for (size_t r = 0; r < fd.rows.size(); ++r) {
              const Eigen::Index s = fd.rows[r];
              for (int ch = 0; ch < C; ++ch) {
                double v = pred(r, ch);
                if (weighted) v /= w[s];
                if (target == Target::kBrdfCosCos) v /= cc[s];
                const double d = (v - f(s, ch)) * inv_d(s, ch);
                e += d * d;
              }
            }
            err[l][k] = e;  // sum over the fold's samples and channels
          }
        }
        Candidate best;
        best.score = std::numeric_limits<double>::infinity();
        for (size_t l = 0; l < L; ++l) {
          double total = 0;
          for (int k = 0; k < rep.n_folds; ++k) total += err[l][k];
          const double score = std::sqrt(total / (double(rep.n_scored) * C));
          if (!(score < best.score)) continue;
          // Standard error from the spread of the per-fold mean squared errors.
          std::vector<double> mse(rep.n_folds);
          double mean = 0;
          for (int k = 0; k < rep.n_folds; ++k) {
            mse[k] = err[l][k] / (double(std::max<Eigen::Index>(fold_scored[k], 1)) * C);
            mean += mse[k] / rep.n_folds;
          }
          double var = 0;
          for (double v : mse) var += (v - mean) * (v - mean);
          var /= std::max(1, rep.n_folds - 1);
          best.family = family;
          best.target = target;
          best.order = order;
          best.n_coefficients = Pn;
          best.lambda = rel[l] * base;
          best.score = score;
          best.score_se = std::sqrt(var / rep.n_folds) / (2 * std::max(score, 1e-300));
        }
        rep.candidates.push_back(best);
        if (best.score < family_best) {
          family_best = best.score;
          misses = 0;
        } else {
          ++misses;
        }
      }
    }
  }
  if (rep.candidates.empty())
    throw hsh::Error("model selection: no candidate fits in " + std::to_string(cap) + " coefficients (" +
                     std::to_string(S) + " samples)");
  std::sort(rep.candidates.begin(), rep.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
  rep.best = rep.candidates.front();
  const double threshold = rep.best.score + rep.best.score_se;
  rep.chosen = rep.best;
  for (const Candidate& c : rep.candidates) {
    if (c.score > threshold) continue;
    if (c.n_coefficients < rep.chosen.n_coefficients ||
        (c.n_coefficients == rep.chosen.n_coefficients && c.score < rep.chosen.score))
      rep.chosen = c;
  }
  rep.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace hshfit
