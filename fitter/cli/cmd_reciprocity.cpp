// hshfit reciprocity MEASUREMENTS [--basis F] [--order N] [--channel NAME]
//   [--target brdf-coscos|brdf] [--tolerance-deg T] [--alpha A] [--no-sigma] [--no-diagnosis]
//   [--format F] [--quantity Q] [--json]
// How far the data violate Helmholtz reciprocity, whether that is beyond the
// noise, and where (fitter/include/hshfit/reciprocity.h defines every number).
// CONVENTIONS 7: JSON keys violation_l2, f_statistic, p_value, n_pairs,
// pair_rel_diff_median, pair_rel_diff_p95 (overall; null when undefined, e.g.
// no swapped pairs), plus channels (name -> the same keys and more),
// by_incidence, by_outgoing, diagnosis and warnings. Issue 21 added
// model_test_valid and model_test_reason (reciprocity.h, section 5;
// `significant` is null when the model test is not valid), the pair test's
// significance (pair_mean_oriented_diff, pair_t_statistic, pair_p_value,
// pair_significant), the overall verdict (verdict, verdict_from,
// non_reciprocal) and the diagnosis's pair evidence (diagnosis.evidence,
// model_best, pair_best, variants[].pair_rel_diff_median, ...).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "cli.h"
#include "cli_data.h"
#include "hsh/angles.h"
#include "validators.h"
#include "hsh/error.h"
#include "hshfit/reciprocity.h"

namespace hshfit::cli {
namespace {

using hsh::kDegree;

struct ReciprocityCliOptions {
  std::string input, basis = "isotropic-hsh", channel, target = "brdf-coscos";
  ImportFlags import;
  int order = 6;
  double tolerance_deg = 1.0, alpha = 0.05, diagnosis_max_theta_deg = 85, theta_h_warp = 1.0;
  bool no_sigma = false, no_diagnosis = false, json = false;
};

// NaN and infinities as JSON null.
nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// p < alpha, or null when p is undefined.
nlohmann::json Below(double p, double alpha) { return std::isnan(p) ? nlohmann::json(nullptr) : nlohmann::json(p < alpha); }

std::string Pct(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::setprecision(3) << 100 * v << " %";
  return os.str();
}

std::string Gen(double v) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream os;
  os << std::setprecision(4) << v;
  return os.str();
}

nlohmann::json BinsJson(const std::vector<ViolationBin>& bins, const std::vector<std::string>& names, bool groups,
                        const char* angle) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& b : bins) {
    nlohmann::json r;
    if (groups) {
      r[std::string(angle) + "_deg"] = b.lo / kDegree;
    } else {
      r["lo_deg"] = b.lo / kDegree;
      r["hi_deg"] = b.hi / kDegree;
    }
    r["n"] = b.n;
    r["violation_l2"] = b.violation_l2;
    for (size_t c = 0; c < names.size(); ++c) r["channels"][names[c]] = b.channel_violation[c];
    a.push_back(r);
  }
  return a;
}

void BinsHuman(std::ostream& h, const std::vector<ViolationBin>& bins, const std::vector<std::string>& names,
               bool groups, const char* angle) {
  h << "    " << std::setw(13) << std::left << (std::string(angle) + (groups ? " (deg)" : " bin")) << std::right
    << std::setw(7) << "n" << std::setw(12) << "all";
  if (names.size() > 1)
    for (const auto& n : names) h << std::setw(12) << n;
  h << "\n";
  for (const auto& b : bins) {
    std::ostringstream label;
    label << std::fixed << std::setprecision(1);
    if (groups)
      label << b.lo / kDegree;
    else
      label << b.lo / kDegree << "-" << b.hi / kDegree;
    h << "    " << std::setw(13) << std::left << label.str() << std::right << std::setw(7) << b.n << std::setw(12)
      << Pct(b.violation_l2);
    if (names.size() > 1)
      for (double v : b.channel_violation) h << std::setw(12) << Pct(v);
    h << "\n";
  }
}

int RunReciprocity(const ReciprocityCliOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ReciprocityOptions ro;
  ro.family = hsh::FamilyFromString(o.basis);
  ro.order = o.order;
  ro.theta_h_warp = o.theta_h_warp;
  ro.target = TargetFromString(o.target);
  ro.use_sigma = !o.no_sigma;
  ro.tolerance = o.tolerance_deg * kDegree;
  ro.alpha = o.alpha;
  ro.diagnose = !o.no_diagnosis;
  ro.diagnosis_max_theta = o.diagnosis_max_theta_deg * kDegree;
  if (const std::string why = ro.Invalid(); !why.empty()) throw hsh::Error("reciprocity: " + why);

  Measurements data = LoadMeasurements(o.input, o.import);
  if (!o.channel.empty()) data = SelectChannel(data, o.channel, o.input);
  const ReciprocityReport r = MeasureReciprocity(data, ro);
  const ModelTest& m = r.model;
  const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json j;
  j["input"] = o.input;
  j["basis"] = o.basis;
  j["order"] = o.order;
  j["theta_h_warp"] = o.theta_h_warp;
  j["target"] = o.target;
  j["n_samples"] = r.n_samples;
  j["n_reciprocal"] = m.n_reciprocal;
  j["n_complement"] = m.n_complement;
  j["rank_reciprocal"] = m.rank_reciprocal;
  j["rank_full"] = m.rank_full;
  j["df1"] = m.df1;
  j["df2"] = m.df2;
  j["weighted"] = m.weighted;
  j["alpha"] = o.alpha;
  j["violation_l2"] = m.violation_l2;
  j["f_statistic"] = Num(m.f_statistic);
  j["p_value"] = Num(m.p_value);
  j["model_test_valid"] = r.validity.valid;
  j["model_test_reason"] = r.validity.reason;
  j["significant"] = r.validity.valid ? Below(m.p_value, o.alpha) : nlohmann::json(nullptr);
  j["tolerance_deg"] = o.tolerance_deg;
  j["n_pairs"] = r.pairs.n_pairs;
  j["pair_rel_diff_median"] = Num(r.pairs.median);
  j["pair_rel_diff_p95"] = Num(r.pairs.p95);
  j["pair_weighted"] = r.pairs.weighted;
  j["pair_mean_oriented_diff"] = Num(r.pairs.mean_oriented);
  j["pair_t_statistic"] = Num(r.pairs.t_statistic);
  j["pair_p_value"] = Num(r.pairs.p_value);
  j["pair_significant"] = Below(r.pairs.p_value, o.alpha);
  if (r.pairs.n_pairs == 0) j["pair_test"] = "no swapped pairs within the tolerance";
  j["verdict"] = r.verdict;
  j["verdict_from"] = r.verdict_from;
  j["non_reciprocal"] = r.verdict_from == "none" ? nlohmann::json(nullptr) : nlohmann::json(r.non_reciprocal);
  j["channels"] = nlohmann::json::object();
  for (size_t c = 0; c < m.channels.size(); ++c) {
    const auto& ch = m.channels[c];
    const auto& pc = r.channels[c].pairs;
    j["channels"][ch.channel] = {{"violation_l2", ch.violation_l2},
                                 {"violation_l2_complement", ch.violation_l2_complement},
                                 {"f_statistic", Num(ch.f_statistic)},
                                 {"p_value", Num(ch.p_value)},
                                 {"nrmse_reciprocal", ch.nrmse_reciprocal},
                                 {"nrmse_full", ch.nrmse_full},
                                 {"reduced_chi2", Num(ch.reduced_chi2)},
                                 {"model_test_valid", static_cast<bool>(r.validity.channel_valid[c])},
                                 {"n_pairs", pc.n_pairs},
                                 {"pair_rel_diff_median", Num(pc.median)},
                                 {"pair_rel_diff_p95", Num(pc.p95)},
                                 {"pair_mean_oriented_diff", Num(pc.mean_oriented)},
                                 {"pair_t_statistic", Num(pc.t_statistic)},
                                 {"pair_p_value", Num(pc.p_value)}};
  }
  j["by_incidence"] = BinsJson(r.by_incidence, data.channels, r.incidence_groups, "theta_i");
  j["by_incidence_kind"] = r.incidence_groups ? "measured incidences" : "theta_i bins";
  j["by_outgoing"] = BinsJson(r.by_outgoing, data.channels, false, "theta_o");
  {
    const Diagnosis& d = r.diagnosis;
    nlohmann::json dj = {{"run", d.run}, {"n_samples", d.n_samples}, {"best", d.best}, {"verdict", d.verdict},
                         {"mixup_found", d.mixup_found}, {"notes", d.notes},
                         {"max_theta_deg", o.diagnosis_max_theta_deg}, {"evidence", d.evidence},
                         {"model_best", d.model_best}, {"pair_best", d.pair_best}};
    dj["variants"] = nlohmann::json::array();
    for (const auto& v : d.variants)
      dj["variants"].push_back({{"name", v.name}, {"description", v.description}, {"violation_l2", v.violation_l2},
                                {"n_pairs", v.pairs.n_pairs}, {"pair_rel_diff_median", Num(v.pairs.median)},
                                {"pair_rel_diff_p95", Num(v.pairs.p95)},
                                {"pair_mean_oriented_diff", Num(v.pairs.mean_oriented)},
                                {"pair_p_value", Num(v.pairs.p_value)}});
    j["diagnosis"] = dj;
  }
  j["warnings"] = r.warnings;
  j["time_s"] = time_s;

  std::ostringstream h;
  h << "reciprocity of " << o.input << ": " << r.n_samples << " samples x " << data.n_channels() << " channel(s), "
    << o.basis << " order " << o.order << " (" << m.n_reciprocal << " reciprocal + " << m.n_complement
    << " complement functions, rank " << m.rank_full << "), tested quantity "
    << (ro.target == Target::kBrdf         ? "f"
        : ro.target == Target::kBrdfCosCos ? "f cos theta_i cos theta_o"
                                           : "f sqrt(cos^2 theta_i + eps^2) sqrt(cos^2 theta_o + eps^2)")
    << ", "
    << (m.weighted ? "weighted by 1/sigma^2" : "unweighted") << "\n";
  h << "  model test: violation_l2 " << Pct(m.violation_l2) << ", F " << Gen(m.f_statistic) << " (df " << m.df1
    << ", " << m.df2 << "), p-value " << Gen(m.p_value);
  if (!r.validity.valid)
    h << " -> cannot judge these data\n    why: " << r.validity.reason;
  else if (std::isfinite(m.p_value))
    h << (m.p_value < o.alpha ? " -> significant" : " -> not significant") << " at alpha " << o.alpha;
  h << "\n";
  if (m.channels.size() > 1) h << "    (overall p-value: Bonferroni over channels)\n";
  for (size_t c = 0; c < m.channels.size(); ++c) {
    const auto& ch = m.channels[c];
    h << "    " << ch.channel << ": violation_l2 " << Pct(ch.violation_l2) << " (complement part " << Pct(ch.violation_l2_complement)
      << "), F " << Gen(ch.f_statistic) << ", p " << Gen(ch.p_value) << ", fit nrmse " << Pct(ch.nrmse_reciprocal)
      << " reciprocal, " << Pct(ch.nrmse_full) << " with complement";
    if (m.weighted) h << ", reduced chi2 " << Gen(ch.reduced_chi2);
    h << "\n";
  }
  if (r.pairs.n_pairs == 0) {
    h << "  pair test: no pairs (no sample's swapped configuration was measured within " << o.tolerance_deg
      << " deg); " << (r.validity.valid ? "the model-based test above stands alone" : "neither test can judge")
      << "\n";
  } else {
    h << "  pair test: " << r.pairs.n_pairs << " swapped pairs within " << o.tolerance_deg
      << " deg: pair_rel_diff median " << Pct(r.pairs.median) << ", 95th percentile " << Pct(r.pairs.p95)
      << "; mean oriented difference "
      << (r.pairs.weighted ? Gen(r.pairs.mean_oriented) + " sigma" : Pct(r.pairs.mean_oriented)) << ", t "
      << Gen(r.pairs.t_statistic) << ", p-value " << Gen(r.pairs.p_value);
    if (std::isfinite(r.pairs.p_value))
      h << (r.pairs.p_value < o.alpha ? " -> significant" : " -> not significant") << " at alpha " << o.alpha;
    h << "\n";
    if (r.channels.size() > 1)
      for (const auto& ch : r.channels)
        h << "    " << ch.name << ": median " << Pct(ch.pairs.median) << ", 95th percentile " << Pct(ch.pairs.p95)
          << "\n";
  }
  h << "  verdict: " << r.verdict << "\n";
  h << "  where: violation_l2 (non-reciprocal excess / data) by " << (r.incidence_groups ? "measured incidence" : "incidence bin") << "\n";
  BinsHuman(h, r.by_incidence, data.channels, r.incidence_groups, "theta_i");
  h << "  and by outgoing polar angle\n";
  BinsHuman(h, r.by_outgoing, data.channels, false, "theta_o");
  if (r.diagnosis.run) {
    h << "  diagnosis (" << r.diagnosis.n_samples << " samples with theta_i, theta_o <= " << o.diagnosis_max_theta_deg
      << " deg), violation_l2 and median pair_rel_diff of transformed data (decided by "
      << (r.diagnosis.evidence == "pairs" ? "the pairs" : r.diagnosis.evidence == "model" ? "the model" : "neither")
      << "):\n";
    for (const auto& v : r.diagnosis.variants)
      h << "    " << std::setw(22) << std::left << v.name << std::right << std::setw(10) << Pct(v.violation_l2)
        << std::setw(10) << Pct(v.pairs.median) << "  " << v.description << "\n";
    h << "  diagnosis verdict: " << r.diagnosis.verdict << "\n";
  }
  for (const auto& n : r.diagnosis.notes) h << "  note: " << n << "\n";
  for (const auto& w : r.warnings) h << "  warning: " << w << "\n";
  Emit(o.json, j, h.str());
  return 0;
}

}  // namespace

void RegisterReciprocity(CLI::App& app, Runner* run) {
  auto o = std::make_shared<ReciprocityCliOptions>();
  auto* sub = app.add_subcommand("reciprocity", "measure how far measurements violate Helmholtz reciprocity");
  sub->add_option("input", o->input, "measurement file (HDF5, or any importable format)")->required();
  AddImportFlags(sub, &o->import);
  sub->add_option("--basis", o->basis,
                  "basis family (isotropic or anisotropic; default assumes isotropic data; halfdiff-hsh puts "
                  "retro-reflection at theta_d = 0, its complement is the odd phi_d degrees)")
      ->capture_default_str()
      ->check(NameOf(hsh::FamilyFromString));
  sub->add_option("--theta-h-warp", o->theta_h_warp,
                  "halfdiff-hsh(-aniso): theta_h enters the basis and its complement as (pi/2) (theta_h / (pi/2))^G, "
                  "0 < G <= 1 (1: unwarped)")
      ->capture_default_str();
  sub->add_option("--order", o->order, "basis order N of both the reciprocal basis and its complement")
      ->capture_default_str()
      ->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--channel", o->channel, "test only this channel");
  sub->add_option("--target", o->target,
                  "tested quantity: brdf-coscos (f cos theta_i cos theta_o, bounded) or brdf")
      ->capture_default_str()
      ->check(NameOf(TargetFromString));
  sub->add_option("--tolerance-deg", o->tolerance_deg, "angular tolerance of the swapped-pair matching, degrees")
      ->capture_default_str()
      ->check(FiniteIn(0, 90));
  sub->add_option("--alpha", o->alpha, "significance level of the verdicts")->capture_default_str()->check(FiniteAbove(0, 1));
  sub->add_option("--diagnosis-max-theta-deg", o->diagnosis_max_theta_deg,
                  "the diagnosis uses samples with theta_i, theta_o up to this")
      ->capture_default_str()
      ->check(FiniteAbove(0, 90));
  sub->add_flag("--no-sigma", o->no_sigma, "ignore /samples/sigma (unweighted fits)");
  sub->add_flag("--no-diagnosis", o->no_diagnosis, "skip the cosine-factor and convention diagnosis");
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunReciprocity(*o); }; });
}

}  // namespace hshfit::cli
