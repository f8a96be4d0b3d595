// The reciprocity report: model test, pair test, where-tables and diagnosis
// put together (reciprocity.h).
#include "hshfit/reciprocity.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hsh/angles.h"
#include "hsh/error.h"
#include "hshfit/model_evaluation.h"
#include "internal/text_format.h"

namespace hshfit {
namespace {

using hsh::kDegree;
using internal::Number;
using internal::Percent;
// Measured incidence angles within this of a group's smallest form the group.
constexpr double kIncidenceGroupGap = 0.5 * kDegree;
// Width of the theta bins of the where-tables.
constexpr double kBinWidth = 10 * kDegree;

// Section 6 of reciprocity.h: which test decides, and its sentence.
void Conclude(const ReciprocityOptions& o, ReciprocityReport* r) {
  const ModelTest& m = r->model;
  const PairTest& p = r->pairs;
  const std::string pairs = std::to_string(p.n_pairs) + " swapped pairs: median pair_rel_diff " + Percent(p.median) +
                            ", mean oriented difference " +
                            (p.weighted ? Number(p.mean_oriented) + " sigma" : Percent(p.mean_oriented)) +
                            ", p-value " + Number(p.p_value);
  const std::string a = " at alpha " + Number(o.alpha);
  if (r->validity.valid) {
    r->verdict_from = "model";
    r->non_reciprocal = m.p_value < o.alpha;
    r->verdict = std::string(r->non_reciprocal ? "significantly non-reciprocal" : "not significantly non-reciprocal") +
                 a + " by the model test (violation_l2 " + Percent(m.violation_l2) + ", p-value " +
                 Number(m.p_value) + ")";
    return;
  }
  if (p.n_pairs >= kMinSignificancePairs && std::isfinite(p.p_value)) {
    r->verdict_from = "pairs";
    r->non_reciprocal = p.p_value < o.alpha;
    r->verdict = std::string(r->non_reciprocal ? "significantly non-reciprocal" : "not significantly non-reciprocal") +
                 a + " by the pair test (" + pairs + "); the model test cannot judge these data";
    return;
  }
  r->verdict_from = "none";
  r->non_reciprocal = false;
  r->verdict = "cannot judge: the model test cannot judge these data and " +
               std::string(p.n_pairs == 0 ? "no swapped pairs were measured" : "too few swapped pairs were measured") +
               " within the tolerance";
}

// Rows of the where-table from a bin label per sample (-1: none).
std::vector<ViolationBin> Tabulate(const std::vector<int>& bin, std::vector<ViolationBin> rows,
                                   const Eigen::MatrixXd& anti, const Eigen::MatrixXd& y) {
  const Eigen::Index C = y.cols();
  std::vector<Eigen::VectorXd> a2(rows.size(), Eigen::VectorXd::Zero(C)), y2(rows.size(), Eigen::VectorXd::Zero(C));
  for (Eigen::Index s = 0; s < y.rows(); ++s) {
    const int b = bin[static_cast<size_t>(s)];
    if (b < 0) continue;
    ++rows[b].n;
    a2[b] += anti.row(s).transpose().cwiseAbs2();
    y2[b] += y.row(s).transpose().cwiseAbs2();
  }
  std::vector<ViolationBin> out;
  for (size_t b = 0; b < rows.size(); ++b) {
    if (rows[b].n == 0) continue;
    ViolationBin r = rows[b];
    r.violation_l2 = y2[b].sum() > 0 ? std::sqrt(a2[b].sum() / y2[b].sum()) : 0.0;
    for (Eigen::Index c = 0; c < C; ++c) r.channel_violation.push_back(y2[b][c] > 0 ? std::sqrt(a2[b][c] / y2[b][c]) : 0.0);
    out.push_back(r);
  }
  return out;
}

std::vector<ViolationBin> ThetaBins(const Eigen::VectorXd& theta, const Eigen::MatrixXd& anti,
                                    const Eigen::MatrixXd& y) {
  const int n_bins = static_cast<int>(std::ceil(0.5 * hsh::kPi / kBinWidth - 1e-9));
  std::vector<ViolationBin> rows(static_cast<size_t>(n_bins));
  for (int b = 0; b < n_bins; ++b) rows[b].lo = b * kBinWidth, rows[b].hi = std::min((b + 1) * kBinWidth, 0.5 * hsh::kPi);
  std::vector<int> bin(static_cast<size_t>(theta.size()));
  for (Eigen::Index s = 0; s < theta.size(); ++s)
    bin[s] = std::clamp(static_cast<int>(std::floor(theta[s] / kBinWidth)), 0, n_bins - 1);
  return Tabulate(bin, rows, anti, y);
}

// Measured incidence groups when there are few; empty when there are many.
std::vector<ViolationBin> IncidenceGroups(const Eigen::VectorXd& theta_i, const Eigen::MatrixXd& anti,
                                          const Eigen::MatrixXd& y) {
  const Eigen::Index S = theta_i.size();
  std::vector<Eigen::Index> order(static_cast<size_t>(S));
  for (Eigen::Index s = 0; s < S; ++s) order[s] = s;
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return theta_i[a] < theta_i[b]; });
  std::vector<int> bin(static_cast<size_t>(S), -1);
  std::vector<ViolationBin> rows;
  std::vector<double> sum;
  double start = 0;  // first angle of the current group
  for (size_t k = 0; k < order.size(); ++k) {
    const double t = theta_i[order[k]];
    if (k == 0 || t - start > kIncidenceGroupGap) {
      start = t;
      if (static_cast<int>(rows.size()) == kMaxIncidenceGroups) return {};
      rows.emplace_back();
      sum.push_back(0);
    }
    bin[order[k]] = static_cast<int>(rows.size()) - 1;
    sum.back() += t;
  }
  std::vector<Eigen::Index> count(rows.size(), 0);
  for (int b : bin) ++count[b];
  for (size_t b = 0; b < rows.size(); ++b) rows[b].lo = rows[b].hi = sum[b] / double(count[b]);
  return Tabulate(bin, rows, anti, y);
}

}  // namespace

std::string ReciprocityOptions::Invalid() const {
  if (order < 0 || order > hsh::kMaxOrder) return "order must be in [0, " + std::to_string(hsh::kMaxOrder) + "]";
  if (const std::string why = ThetaHWarpProblem(family, theta_h_warp); !why.empty()) return why;
  if (!(tolerance > 0 && tolerance < 0.5 * hsh::kPi)) return "tolerance must be in (0, 90) degrees";
  if (!(rank_tolerance > 0 && rank_tolerance < 1)) return "rank tolerance must be in (0, 1)";
  if (!(alpha > 0 && alpha < 1)) return "alpha must be in (0, 1)";
  if (!(diagnosis_max_theta > 0 && diagnosis_max_theta < 0.5 * hsh::kPi))
    return "diagnosis maximum theta must be in (0, 90) degrees";
  return "";
}

ReciprocityReport MeasureReciprocity(const Measurements& data, const ReciprocityOptions& options) {
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("reciprocity: " + why);
  ReciprocityReport r;
  const Eigen::Index S = data.size();
  r.n_samples = S;
  if (S == 0) throw hsh::Error("reciprocity: no samples");
  data.Validate("MeasureReciprocity: measurements");
  const Eigen::MatrixXd y = data.BrdfValues();
  Eigen::MatrixXd sigma;
  if (options.use_sigma && data.sigma.size() > 0) {
    sigma = data.sigma;
    if (data.quantity == Quantity::kBrdfCos)
      for (Eigen::Index s = 0; s < S; ++s) sigma.row(s) /= std::cos(data.x.theta_o[s]);
  }
  if (!y.allFinite() || (sigma.size() && !sigma.allFinite()))
    throw hsh::Error("reciprocity: BRDF values are not finite (brdf_cos samples at theta_o = 90 degrees?)");
  const bool iso = hsh::IsIsotropic(options.family);

  Eigen::MatrixXd q = y, q_sigma = sigma;  // the tested quantity
  if (options.target != Target::kBrdf) {
    const Eigen::VectorXd cc = TargetFactor(data.x, options.target);
    q = cc.asDiagonal() * y;
    if (sigma.size()) q_sigma = cc.asDiagonal() * sigma;
  }
  r.model = TestReciprocalModel(data.x, q, q_sigma, data.channels, options.family, options.order,
                                options.rank_tolerance, options.theta_h_warp);
  const ModelTest& m = r.model;
  const int P = m.n_reciprocal + m.n_complement;
  if (m.df1 == 0) {
    r.warnings.push_back("the samples do not determine any of the complement's " + std::to_string(m.n_complement) +
                         " functions: no model-based test (f_statistic and p_value undefined)");
  } else if (m.rank_full < P) {
    r.warnings.push_back("the samples determine only " + std::to_string(m.rank_full) + " of the " +
                         std::to_string(P) + " functions (complement: " + std::to_string(m.df1) + " of " +
                         std::to_string(m.n_complement) +
                         "); violation_l2_complement is then one minimum-norm split among many (violation_l2 "
                         "is not affected)");
  }
  if (!iso) {
    const double spread = data.x.phi_i.maxCoeff() - data.x.phi_i.minCoeff();
    if (spread < options.tolerance)
      r.warnings.push_back("all samples share one incidence azimuth: their swapped configurations lie at other "
                           "azimuths, so an anisotropic family tests reciprocity only through its smoothness; "
                           "prefer an isotropic family");
  }
  r.validity = JudgeModelTest(m);
  // A valid test can still be a misfit one (the complement removing more):
  // then the p-value also reflects misfit.
  for (size_t c = 0; c < m.channels.size(); ++c) {
    const auto& ch = m.channels[c];
    if (r.validity.channel_valid[c] && m.weighted && ch.reduced_chi2 > kMisfitChi2)
      r.warnings.push_back(ch.channel + ": the model does not fit to the noise level (reduced chi-square " +
                           Number(ch.reduced_chi2) + "): the p-value also reflects model misfit");
  }

  r.swapped_pairs = FindSwappedPairs(data.x, options.tolerance, iso);
  for (int c = 0; c < data.n_channels(); ++c) {
    const Eigen::VectorXd s =
        sigma.size() ? Eigen::VectorXd(sigma.col(std::min<Eigen::Index>(c, sigma.cols() - 1))) : Eigen::VectorXd();
    r.channels.push_back({data.channels[c], SummarisePairs(r.swapped_pairs, data.x, Eigen::VectorXd(y.col(c)), s)});
  }
  r.pairs = SummarisePairs(r.swapped_pairs, data.x, y, sigma);

  r.by_incidence = IncidenceGroups(data.x.theta_i, m.excess, q);
  r.incidence_groups = !r.by_incidence.empty();
  if (!r.incidence_groups) r.by_incidence = ThetaBins(data.x.theta_i, m.excess, q);
  r.by_outgoing = ThetaBins(data.x.theta_o, m.excess, q);

  if (options.diagnose) r.diagnosis = DiagnoseMixups(data.x, y, sigma, options, m.p_value, r.validity.valid);
  Conclude(options, &r);
  return r;
}

}  // namespace hshfit
