// Diagnosis of the classic mistakes behind non-reciprocal data: cosine
// factors and one-sided azimuth conventions (reciprocity.h, section 4).
#include <cmath>
#include <functional>

#include "hsh/error.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/reciprocity.h"
#include "internal/text_format.h"

namespace hshfit {
namespace {

using internal::Percent;

struct Variant {
  const char* name;
  const char* description;
  // Per-sample factor on values and sigmas (cosine variants), or nullptr.
  std::function<double(const hsh::Direction& in, const hsh::Direction& out)> factor;
  // New outgoing azimuth (labelling variants), or nullptr.
  std::function<double(double phi_o)> phi_o;
};

std::vector<Variant> Variants(bool isotropic) {
  std::vector<Variant> v = {
      {"as-is", "the values as given", [](auto, auto) { return 1.0; }, nullptr},
      {"divide-cos-theta-o", "values / cos theta_o (undoes a cosine-weighted f cos theta_o)",
       [](auto, const hsh::Direction& o) { return 1 / std::cos(o.theta); }, nullptr},
      {"multiply-cos-theta-i", "values * cos theta_i (turns f cos theta_o into the reciprocal f cos theta_i cos theta_o)",
       [](const hsh::Direction& i, auto) { return std::cos(i.theta); }, nullptr},
      {"divide-cos-theta-i", "values / cos theta_i (undoes f cos theta_i)",
       [](const hsh::Direction& i, auto) { return 1 / std::cos(i.theta); }, nullptr},
      {"multiply-cos-theta-o", "values * cos theta_o (undoes f / cos theta_o; turns f cos theta_i into f cos theta_i cos theta_o)",
       [](auto, const hsh::Direction& o) { return std::cos(o.theta); }, nullptr},
  };
  if (!isotropic) {
    v.push_back({"phi-o-plus-pi", "phi_o -> phi_o + pi (one azimuth measured from the opposite side)", nullptr,
                 [](double p) { return std::fmod(p + hsh::kPi, 2 * hsh::kPi); }});
    v.push_back({"phi-o-mirrored", "phi_o -> -phi_o (one azimuth with the opposite handedness)", nullptr,
                 [](double p) { return p == 0 ? 0.0 : 2 * hsh::kPi - p; }});
  }
  return v;
}

// The index of the smallest score (first on ties); `score` may be NaN (skipped).
size_t Smallest(const std::vector<DiagnosisVariant>& v, double (*score)(const DiagnosisVariant&)) {
  size_t best = 0;
  for (size_t k = 1; k < v.size(); ++k)
    if (score(v[k]) < score(v[best]) || (std::isnan(score(v[best])) && !std::isnan(score(v[k])))) best = k;
  return best;
}

double ModelScore(const DiagnosisVariant& v) { return v.violation_l2; }
double PairScore(const DiagnosisVariant& v) { return v.pairs.median; }

// The verdict sentence for a found fix `best`; `change` says by how much.
std::string FixVerdict(const std::string& best, const std::string& change) {
  if (best == "divide-cos-theta-o" || best == "multiply-cos-theta-i")
    return "values look cosine-weighted (f cos theta_o stored as a BRDF): divide by cos theta_o" + change +
           "; multiplying by cos theta_i, which gives the reciprocal f cos theta_i cos theta_o, works as "
           "well: reciprocity cannot tell the two apart";
  if (best == "divide-cos-theta-i" || best == "multiply-cos-theta-o")
    return "values look like f cos theta_i (or f / cos theta_o): divide by cos theta_i" + change +
           "; multiplying by cos theta_o works as well: reciprocity cannot tell the two apart";
  if (best == "phi-o-plus-pi") return "one azimuth looks measured from the opposite side: phi_o -> phi_o + pi" + change;
  return "one azimuth looks measured with the opposite handedness: phi_o -> -phi_o" + change;
}

}  // namespace

Diagnosis DiagnoseMixups(const hsh::DirectionPairs& x, const Eigen::MatrixXd& values, const Eigen::MatrixXd& sigma,
                         const ReciprocityOptions& options, double p_value, bool model_test_valid) {
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("DiagnoseMixups: " + why);
  ValidateSamples(x, values, sigma, "DiagnoseMixups");
  Diagnosis d;
  const bool iso = hsh::IsIsotropic(options.family);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index s = 0; s < x.size(); ++s)
    if (x.theta_i[s] <= options.diagnosis_max_theta && x.theta_o[s] <= options.diagnosis_max_theta) rows.push_back(s);
  d.n_samples = static_cast<Eigen::Index>(rows.size());
  const Eigen::Index n = d.n_samples;
  hsh::DirectionPairs xr(n);
  Eigen::MatrixXd yr(n, values.cols()), sr(sigma.size() ? n : 0, sigma.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    xr.set(k, x.in(rows[k]), x.out(rows[k]));
    yr.row(k) = values.row(rows[k]);
    if (sigma.size()) sr.row(k) = sigma.row(rows[k]);
  }
  std::vector<std::string> names;
  for (Eigen::Index c = 0; c < values.cols(); ++c) names.push_back("c" + std::to_string(c));
  const double max_deg = options.diagnosis_max_theta * 180 / hsh::kPi;
  // The cosine variants keep the directions, so they share the pairs.
  const std::vector<SwappedPair> pairs = FindSwappedPairs(xr, options.tolerance, iso);

  for (const Variant& v : Variants(iso)) {
    hsh::DirectionPairs xv = xr;
    Eigen::MatrixXd yv = yr, sv = sr;
    const Eigen::VectorXd cc = TargetFactor(xr, options.target);
    for (Eigen::Index k = 0; k < n; ++k) {
      double f = cc[k];
      if (v.factor) f *= v.factor(xr.in(k), xr.out(k));
      else xv.phi_o[k] = v.phi_o(xr.phi_o[k]);
      yv.row(k) *= f;
      if (sv.size()) sv.row(k) *= f;
    }
    try {
      const ModelTest t = TestReciprocalModel(xv, yv, sv, names, options.family, options.order, options.rank_tolerance,
                                              options.theta_h_warp);
      const PairTest pt = SummarisePairs(v.factor ? pairs : FindSwappedPairs(xv, options.tolerance, iso), xv, yv, sv);
      d.variants.push_back({v.name, v.description, t.violation_l2, pt});
    } catch (const hsh::Error& e) {
      d.notes.push_back("diagnosis not run on the " + std::to_string(n) + " samples within " +
                        std::to_string(int(std::lround(max_deg))) + " degrees: " + e.what());
      d.variants.clear();
      return d;
    }
  }
  d.run = true;
  if (iso)
    d.notes.push_back("labelling conventions (phi_o + pi, -phi_o) not tested: an isotropic family cannot see them");
  const size_t model_best = Smallest(d.variants, ModelScore), pair_best = Smallest(d.variants, PairScore);
  const DiagnosisVariant& as_is = d.variants[0];
  const bool have_pairs = as_is.pairs.n_pairs >= kMinDiagnosisPairs && std::isfinite(as_is.pairs.median);
  d.model_best = d.variants[model_best].name;
  d.pair_best = have_pairs ? d.variants[pair_best].name : "";
  // Which evidence decides (reciprocity.h, section 4).
  d.evidence = model_test_valid ? "model" : have_pairs ? "pairs" : "none";
  const bool by_pairs = d.evidence == "pairs";
  const size_t best = by_pairs ? pair_best : model_best;
  d.best = d.variants[best].name;
  const double v0 = by_pairs ? as_is.pairs.median : as_is.violation_l2;
  const double vb = by_pairs ? d.variants[best].pairs.median : d.variants[best].violation_l2;
  const double limit = by_pairs ? kPairMarkedImprovement : kMarkedImprovement;
  const double p0 = by_pairs ? as_is.pairs.p_value : p_value;
  const std::string measure = by_pairs ? "median pair_rel_diff " : "violation_l2 ";
  const std::string change = " (" + measure + Percent(v0) + " -> " + Percent(vb) + ")";
  const std::string from = by_pairs ? "the swapped pairs" : "the model test";
  if (d.evidence == "none") {
    d.verdict = "no verdict on mix-ups: the model test cannot judge these data and there are fewer than " +
                std::to_string(kMinDiagnosisPairs) + " swapped pairs";
    return d;
  }
  if (!(p0 < options.alpha)) {
    d.verdict = "the data are not significantly non-reciprocal by " + from + ": no mix-up to diagnose";
    return d;
  }
  if (best == 0 || !(vb < limit * v0)) {
    d.verdict = "no cosine factor" + std::string(iso ? "" : " or azimuth convention") + " makes " +
                (by_pairs ? "the swapped pairs agree markedly better" : "the data markedly more reciprocal") +
                " (best: " + d.best + change + ")";
    return d;
  }
  d.mixup_found = true;
  d.verdict = FixVerdict(d.best, change) + (by_pairs ? " (judged from the swapped pairs: the model test cannot "
                                                       "judge these data)"
                                                     : "");
  return d;
}

}  // namespace hshfit
