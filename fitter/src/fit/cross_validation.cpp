#include "hshfit/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <unordered_map>

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "internal/parallel_for.h"

namespace hshfit {
namespace {
constexpr internal::EnumName<FoldKind> kFoldKinds[] = {{FoldKind::kRandom, "random"},
                                                       {FoldKind::kIncidence, "incidence"}};
}  // namespace

std::string ToString(FoldKind k) { return internal::EnumToString(kFoldKinds, k, "fold kind"); }

FoldKind FoldKindFromString(const std::string& name) { return internal::EnumFromString(kFoldKinds, name, "fold kind"); }

std::vector<int> IncidenceGroups(const hsh::DirectionPairs& x, bool isotropic, int* n_groups,
                                 double tolerance) {
  // Each sample joins the first group (in order of creation) whose centre,
  // the group's first sample, is within `tolerance`; else it starts one.
  // The centres are hashed by cells of side `tolerance`, so only the 27
  // cells around a sample are searched (O(S), not O(S x groups): uniform
  // data have ~S groups); the lowest-numbered centre in range is the first
  // the linear scan would have found.
  const Eigen::Index S = x.size();
  std::vector<Eigen::Vector3d> centres;
  std::vector<int> group(S);
  const bool hashed = tolerance >= 1e-9;  // (cell coordinates of unit vectors stay small)
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  auto cell_of = [&](const Eigen::Vector3d& v, int i) { return static_cast<std::int64_t>(std::floor(v[i] / tolerance)); };
  auto key = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    // A hash of the three cell coordinates; a collision costs one distance test.
    std::uint64_t h = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(b) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return h;
  };
  for (Eigen::Index s = 0; s < S; ++s) {
    const hsh::Direction d = isotropic ? hsh::Direction{x.theta_i[s], 0.0} : x.in(s);
    const Eigen::Vector3d v = hsh::ToCartesian(d);
    int g = -1;
    if (hashed) {
      const std::int64_t c0 = cell_of(v, 0), c1 = cell_of(v, 1), c2 = cell_of(v, 2);
      for (std::int64_t i = c0 - 1; i <= c0 + 1; ++i)
        for (std::int64_t j = c1 - 1; j <= c1 + 1; ++j)
          for (std::int64_t k = c2 - 1; k <= c2 + 1; ++k) {
            const auto it = cells.find(key(i, j, k));
            if (it == cells.end()) continue;
            for (int c : it->second)  // distinct cells may share a key: the distance decides
              if ((g < 0 || c < g) && (centres[c] - v).norm() <= tolerance) g = c;
          }
    } else {
      for (size_t k = 0; k < centres.size(); ++k)
        if ((centres[k] - v).norm() <= tolerance) {
          g = static_cast<int>(k);
          break;
        }
    }
    if (g < 0) {
      g = static_cast<int>(centres.size());
      centres.push_back(v);
      if (hashed) cells[key(cell_of(v, 0), cell_of(v, 1), cell_of(v, 2))].push_back(g);
    }
    group[s] = g;
  }
  *n_groups = static_cast<int>(centres.size());
  return group;
}

std::vector<int> MakeFolds(const hsh::DirectionPairs& x, FoldKind kind, int k, bool isotropic,
                           std::uint64_t seed, int* n_folds) {
  HSH_CHECK(k >= 2, "need at least 2 folds");
  const Eigen::Index S = x.size();
  std::mt19937_64 rng(seed);
  std::vector<int> fold(S);
  if (kind == FoldKind::kIncidence) {
    int n_groups = 0;
    const std::vector<int> group = IncidenceGroups(x, isotropic, &n_groups);
    if (n_groups < 2) throw hsh::Error("incidence folds need at least 2 incidence directions, the data has 1");
    std::vector<int> to_fold(n_groups);
    if (n_groups <= k) {
      std::iota(to_fold.begin(), to_fold.end(), 0);
      *n_folds = n_groups;
    } else {
      std::vector<int> perm(n_groups);
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int g = 0; g < n_groups; ++g) to_fold[perm[g]] = g % k;
      *n_folds = k;
    }
    for (Eigen::Index s = 0; s < S; ++s) fold[s] = to_fold[group[s]];
    return fold;
  }
  if (S < k) throw hsh::Error("cannot make " + std::to_string(k) + " folds of " + std::to_string(S) + " samples");
  std::vector<Eigen::Index> perm(S);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  for (Eigen::Index r = 0; r < S; ++r) fold[perm[r]] = static_cast<int>(r % k);
  *n_folds = k;
  return fold;
}

namespace {

// The samples of one fold.
struct FoldRows {
  std::vector<Eigen::Index> rows;
  hsh::DirectionPairs x;
  Eigen::MatrixXd Y;
  Eigen::VectorXd w;
};

FoldRows SelectFold(const hsh::DirectionPairs& x, const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight,
                    const std::vector<int>& fold, int f) {
  FoldRows r;
  for (Eigen::Index s = 0; s < x.size(); ++s)
    if (fold[s] == f) r.rows.push_back(s);
  if (r.rows.empty()) throw hsh::Error("cross-validation fold " + std::to_string(f) + " is empty");
  const Eigen::Index n = static_cast<Eigen::Index>(r.rows.size());
  r.x.resize(n);
  r.Y.resize(n, Y.cols());
  r.w.resize(row_weight.size() ? n : 0);
  for (Eigen::Index k = 0; k < n; ++k) {
    r.x.set(k, x.in(r.rows[k]), x.out(r.rows[k]));
    r.Y.row(k) = Y.row(r.rows[k]);
    if (row_weight.size()) r.w[k] = row_weight[r.rows[k]];
  }
  return r;
}

NormalEquations Sum(const std::vector<NormalEquations>& per) {
  NormalEquations total = per[0];
  for (size_t f = 1; f < per.size(); ++f) {
    total.G += per[f].G;
    total.B += per[f].B;
    total.yy += per[f].yy;
    total.n_samples += per[f].n_samples;
  }
  return total;
}

}  // namespace

Eigen::MatrixXd CrossValidatedPredictions(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight,
                                          const std::vector<int>& fold, int n_folds, const Eigen::VectorXd& R,
                                          double lambda, const FoldCoefficientAdjust& adjust) {
  HSH_CHECK(static_cast<Eigen::Index>(fold.size()) == x.size(), "one fold per sample");
  std::vector<FoldRows> rows;
  std::vector<NormalEquations> per;
  for (int f = 0; f < n_folds; ++f) {
    rows.push_back(SelectFold(x, Y, row_weight, fold, f));
    per.push_back(AccumulateNormalEquations(basis, rows[f].x, rows[f].Y, rows[f].w));
  }
  const NormalEquations total = Sum(per);
  Eigen::MatrixXd pred(x.size(), Y.cols());
  auto fold_fit = [&](int f) {  // writes fold f's rows of pred only
    const RegularisationPath path(total.G - per[f].G, total.B - per[f].B, total.yy - per[f].yy, R,
                                  total.n_samples - per[f].n_samples);
    Eigen::MatrixXd c = path.Solve(lambda);
    if (adjust) adjust(f, total.G - per[f].G, lambda * R, &c);
    const Eigen::MatrixXd p = PredictRows(basis, rows[f].x, c);  // blocked: the fold's design is never held
    for (size_t k = 0; k < rows[f].rows.size(); ++k) pred.row(rows[f].rows[k]) = p.row(k);
  };
  if (adjust) {
    internal::ParallelFor(n_folds, WorkerThreads(), fold_fit);
  } else {
    for (int f = 0; f < n_folds; ++f) fold_fit(f);
  }
  return pred;
}

CvCurve CrossValidate(const hsh::Basis& basis, const hsh::DirectionPairs& x, const Eigen::MatrixXd& Y,
                      const Eigen::VectorXd& row_weight, const std::vector<int>& fold, int n_folds,
                      const Eigen::VectorXd& R, const std::vector<double>& lambdas) {
  HSH_CHECK(static_cast<Eigen::Index>(fold.size()) == x.size(), "one fold per sample");
  std::vector<NormalEquations> per(n_folds);
  for (int f = 0; f < n_folds; ++f) {
    const FoldRows r = SelectFold(x, Y, row_weight, fold, f);
    per[f] = AccumulateNormalEquations(basis, r.x, r.Y, r.w);
  }
  const NormalEquations total = Sum(per);
  CvCurve cv;
  cv.lambda = lambdas;
  cv.n_folds = n_folds;
  const size_t L = lambdas.size();
  std::vector<std::vector<double>> fold_mse(L, std::vector<double>(n_folds));
  for (int f = 0; f < n_folds; ++f) {
    const RegularisationPath path(total.G - per[f].G, total.B - per[f].B, total.yy - per[f].yy, R,
                                  total.n_samples - per[f].n_samples);
    for (size_t l = 0; l < L; ++l) {
      const Eigen::MatrixXd c = path.Solve(lambdas[l]);
      double err = 0;
      for (Eigen::Index ch = 0; ch < c.cols(); ++ch) {
        const Eigen::VectorXd cc = c.col(ch);
        err += per[f].yy[ch] - 2.0 * cc.dot(per[f].B.col(ch)) + cc.dot(per[f].G * cc);
      }
      fold_mse[l][f] = std::max(err, 0.0) / double(per[f].n_samples);
    }
  }
  cv.mse.resize(L);
  cv.mse_se.resize(L);
  for (size_t l = 0; l < L; ++l) {
    double mean = 0;
    for (double v : fold_mse[l]) mean += v;
    mean /= n_folds;
    double var = 0;
    for (double v : fold_mse[l]) var += (v - mean) * (v - mean);
    var /= std::max(1, n_folds - 1);
    cv.mse[l] = mean;
    cv.mse_se[l] = std::sqrt(var / n_folds);
  }
  cv.best = static_cast<int>(std::min_element(cv.mse.begin(), cv.mse.end()) - cv.mse.begin());
  cv.one_se = cv.best;
  for (size_t l = 0; l < L; ++l)
    if (lambdas[l] > lambdas[cv.one_se] && cv.mse[l] <= cv.mse[cv.best] + cv.mse_se[cv.best])
      cv.one_se = static_cast<int>(l);
  return cv;
}

}  // namespace hshfit
