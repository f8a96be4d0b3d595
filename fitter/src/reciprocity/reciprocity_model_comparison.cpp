// The model-based reciprocity test: reciprocal basis vs reciprocal basis plus
// its complement, nested-model F test (reciprocity.h, section 1), and whether
// it can judge the data (section 5).
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/reciprocity.h"
#include "internal/nested_models.h"
#include "internal/text_format.h"

namespace hshfit {
using internal::FisherUpperTail;
using internal::RankRevealingFit;
using internal::SolveCod;

namespace {

using internal::Number;
using internal::Percent;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

ModelTestValidity JudgeModelTest(const ModelTest& t) {
  ModelTestValidity v;
  if (t.df1 <= 0) {
    v.valid = false;
    v.channel_valid.assign(t.channels.size(), false);
    v.reason = "the samples determine none of the complement's functions";
    return v;
  }
  const std::string limit = t.weighted ? "reduced chi-square at most " + Number(kMisfitChi2)
                                       : "fit nrmse at most " + Percent(kMaxValidNrmse) + " without sigmas";
  std::string bad, fits, dwarfs;
  for (const auto& ch : t.channels) {
    // (a) the fit with the complement does not fit; (b) the complement
    // removes less than what remains (reciprocity.h, section 5).
    const bool misfit = t.weighted ? ch.reduced_chi2 > kMisfitChi2 : ch.nrmse_full > kMaxValidNrmse;
    const bool small = ch.rss_reciprocal - ch.rss_full < ch.rss_full;
    v.channel_valid.push_back(!(misfit && small));
    const std::string what = (t.channels.size() > 1 ? ch.channel + ": " : std::string()) +
                             (t.weighted ? "reduced chi-square " + Number(ch.reduced_chi2)
                                         : "fit nrmse " + Percent(ch.nrmse_full)) +
                             " with the complement, violation_l2 " + Percent(ch.violation_l2);
    std::string& list = !misfit ? fits : small ? bad : dwarfs;
    list += (list.empty() ? "" : "; ") + what;
  }
  v.valid = bad.empty();
  if (!v.valid) {
    v.reason = "the reciprocal model does not fit these data (" + bad + "; needs " + limit +
               ", or a complement that removes more than is left): the excess and the p-value measure misfit, "
               "not violation" +
               (t.weighted ? std::string() : "; without sigmas noise and misfit cannot be told apart");
  } else {
    v.reason = fits.empty() ? "" : "the model fits (" + fits + "; needs " + limit + ")";
    if (!dwarfs.empty())
      v.reason += (v.reason.empty() ? "" : "; ") + std::string("the complement removes more than the misfit leaves (") +
                  dwarfs + ")";
  }
  return v;
}

ModelTest TestReciprocalModel(const hsh::DirectionPairs& x, const Eigen::MatrixXd& values,
                              const Eigen::MatrixXd& sigma, const std::vector<std::string>& channels,
                              hsh::Family family, int order, double rank_tolerance, double theta_h_warp) {
  const Eigen::Index S = x.size(), C = values.cols();
  if (static_cast<Eigen::Index>(channels.size()) != C)
    throw hsh::Error("TestReciprocalModel: " + std::to_string(channels.size()) + " channel names for " +
                     std::to_string(C) + " value columns");
  ValidateSamples(x, values, sigma, "TestReciprocalModel", 0, &channels);
  if (order < 0 || order > hsh::kMaxOrder)
    throw hsh::Error("TestReciprocalModel: order " + std::to_string(order) + " is not in [0, " +
                     std::to_string(hsh::kMaxOrder) + "]");
  if (!(rank_tolerance > 0 && rank_tolerance < 1))
    throw hsh::Error("TestReciprocalModel: rank_tolerance must be in (0, 1)");
  ModelTest t;
  t.family = family;
  t.order = order;
  t.n_reciprocal = hsh::BasisSize(family, order, hsh::Part::kReciprocal);
  t.n_complement = hsh::BasisSize(family, order, hsh::Part::kComplement);
  if (t.n_complement <= 0)
    throw hsh::Error("reciprocity: " + hsh::ToString(family) + " order " + std::to_string(order) +
                     " has no non-reciprocal complement (raise ReciprocityOptions::order or choose another family)");
  const Eigen::Index P = t.n_reciprocal + t.n_complement;
  if (S <= P)
    throw hsh::Error("reciprocity: " + std::to_string(S) + " samples are too few for " + hsh::ToString(family) +
                     " order " + std::to_string(order) + " with its complement (" + std::to_string(t.n_reciprocal) +
                     " + " + std::to_string(t.n_complement) + " functions need more than " + std::to_string(P) +
                     " samples); lower ReciprocityOptions::order");
  const auto B = hsh::MakeBasis(family, order, hsh::Part::kReciprocal, theta_h_warp);
  const auto A = hsh::MakeBasis(family, order, hsh::Part::kComplement, theta_h_warp);
  Eigen::MatrixXd full(S, P);
  full.leftCols(t.n_reciprocal) = BuildDesignMatrix(*B, x);
  full.rightCols(t.n_complement) = BuildDesignMatrix(*A, x);

  t.weighted = sigma.size() > 0;
  t.excess.resize(S, C);
  t.channels.resize(C);
  // One factorisation per weight column (all channels share it for S x 1 sigma).
  const Eigen::Index n_groups = sigma.cols() == C && C > 1 ? C : 1;
  for (Eigen::Index g = 0; g < n_groups; ++g) {
    const Eigen::Index c0 = n_groups == 1 ? 0 : g, nc = n_groups == 1 ? C : 1;
    Eigen::VectorXd w = Eigen::VectorXd::Ones(S);  // row weights 1/sigma
    if (t.weighted) w = sigma.col(std::min<Eigen::Index>(g, sigma.cols() - 1)).cwiseInverse();
    const Eigen::MatrixXd Aw = w.asDiagonal() * full;
    const Eigen::MatrixXd Y = values.middleCols(c0, nc);
    const Eigen::MatrixXd Yw = w.asDiagonal() * Y;
    const RankRevealingFit rec = SolveCod(Aw.leftCols(t.n_reciprocal), Yw, rank_tolerance);
    const RankRevealingFit all = SolveCod(Aw, Yw, rank_tolerance);
    t.rank_reciprocal = std::max(t.rank_reciprocal, rec.rank);
    t.rank_full = std::max(t.rank_full, all.rank);
    const Eigen::Index df1 = all.rank - rec.rank, df2 = S - all.rank;
    t.df1 = df1;
    t.df2 = df2;
    const Eigen::MatrixXd fit_rec = full.leftCols(t.n_reciprocal) * rec.coefficients;
    const Eigen::MatrixXd split = full.rightCols(t.n_complement) * all.coefficients.bottomRows(t.n_complement);
    const Eigen::MatrixXd fit_all = full * all.coefficients;
    const Eigen::MatrixXd excess = fit_all - fit_rec;  // d = P_BA y - P_B y
    t.excess.middleCols(c0, nc) = excess;
    for (Eigen::Index k = 0; k < nc; ++k) {
      ModelTestChannel& ch = t.channels[c0 + k];
      ch.channel = channels[c0 + k];
      const double yy = Y.col(k).squaredNorm();
      ch.rss_reciprocal = (w.asDiagonal() * (Y.col(k) - fit_rec.col(k))).squaredNorm();
      ch.rss_full = (w.asDiagonal() * (Y.col(k) - fit_all.col(k))).squaredNorm();
      ch.violation_l2 = yy > 0 ? excess.col(k).norm() / std::sqrt(yy) : 0.0;
      ch.violation_l2_complement = yy > 0 ? split.col(k).norm() / std::sqrt(yy) : 0.0;
      // RSS_B - RSS_BA = ||d||_w^2 (Pythagoras for nested weighted projections).
      const double delta = std::max(0.0, ch.rss_reciprocal - ch.rss_full);
      ch.nrmse_reciprocal = yy > 0 ? (Y.col(k) - fit_rec.col(k)).norm() / std::sqrt(yy) : 0.0;
      ch.nrmse_full = yy > 0 ? (Y.col(k) - fit_all.col(k)).norm() / std::sqrt(yy) : 0.0;
      ch.reduced_chi2 = t.weighted ? ch.rss_full / double(df2) : kNaN;
      if (df1 <= 0) {
        ch.f_statistic = ch.p_value = kNaN;
      } else if (ch.rss_full <= 0) {  // exact fit: any excess is infinitely significant
        ch.f_statistic = delta > 0 ? std::numeric_limits<double>::infinity() : 0.0;
        ch.p_value = delta > 0 ? 0.0 : 1.0;
      } else {
        ch.f_statistic = (delta / double(df1)) / (ch.rss_full / double(df2));
        ch.p_value = FisherUpperTail(ch.f_statistic, double(df1), double(df2));
      }
    }
  }

  // Overall: pooled violation, Bonferroni-combined p-value.
  double anti2 = 0, yy2 = 0;
  for (Eigen::Index c = 0; c < C; ++c) {
    anti2 += t.excess.col(c).squaredNorm();
    yy2 += values.col(c).squaredNorm();
  }
  t.violation_l2 = yy2 > 0 ? std::sqrt(anti2 / yy2) : 0.0;
  t.f_statistic = t.p_value = kNaN;
  double p_min = 2.0;
  for (const auto& ch : t.channels) {
    if (std::isnan(ch.p_value)) continue;
    if (ch.p_value < p_min) {
      p_min = ch.p_value;
      t.f_statistic = ch.f_statistic;
    }
  }
  if (p_min <= 1.0) t.p_value = std::min(1.0, double(C) * p_min);
  return t;
}

}  // namespace hshfit
