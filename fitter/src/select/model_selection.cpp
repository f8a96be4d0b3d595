#include "hshfit/model_selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>
#include <sstream>

#include "internal/cv_problem.h"
#include "internal/log_link_cv.h"
#include "internal/parallel_for.h"
#include "internal/plausible_fit.h"
#include "hshfit/subset_basis.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit_target.h"
#include "hshfit/regularisation.h"
#include "internal/text_format.h"

namespace hshfit {
namespace {

// Stop raising the order once this many consecutive orders failed to beat
// the best score of the family: the one-SE rule will not pick them, and the
// CV curve of a nested family is unimodal up to noise.
constexpr int kPatience = 3;
// At most this many candidates are fitted and checked when looking for a
// physically plausible one (each costs a design build and the checks).
constexpr int kMaxPhysicsTries = 12;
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

std::string Name(const Candidate& c) {
  return hsh::ToString(c.family) + " order " + std::to_string(c.order) + VariantText(c) + " " + ToString(c.target) +
         " (" + std::to_string(c.n_coefficients) + " coefficients)";
}

// The same model (family, basis variant, link, order, target).
bool SameModel(const Candidate& a, const Candidate& b) {
  return a.family == b.family && a.order == b.order && a.target == b.target && a.theta_h_warp == b.theta_h_warp &&
         a.caps == b.caps && a.link == b.link;
}

// The theta_h warps a family is scored at (model_selection.h).
std::vector<double> WarpsOf(hsh::Family family, const AutoOptions& options) {
  return hsh::IsHalfDiff(family) ? options.theta_h_warps : std::vector<double>{1.0};
}

// The degree caps a family is scored at (model_selection.h): halfdiff-hsh's
// only.
std::vector<hsh::DegreeCaps> CapsOf(hsh::Family family, const AutoOptions& options) {
  return family == hsh::Family::kHalfDiffHsh ? options.halfdiff_caps : std::vector<hsh::DegreeCaps>{{}};
}

// The candidate fitted on all samples, as a model for the physical checks:
// all functions of its order, or those of `keep`. Identity link: from the
// streamed normal equations (design_matrix.h, both cores, no S x P design
// held) solved as CvProblem::FitAll solves them, (G + lambda S R) c = B;
// under the plausibility constraints (albedo <= max_albedo) when
// `plausible`, as the final fit will be, by `solver` when it serves the
// basis (warm-started from its fold 0, recorded as its last solve), else by
// a solver of its own. Log link: LogLinkCv::FitAll (never constrained:
// positive by construction).
Model FitCandidate(const Measurements& data, const internal::ScoreSetup& setup, const Candidate& c, bool use_sigma,
                   bool plausible = false, double max_albedo = 1.0, const std::vector<hsh::BasisIndex>& keep = {},
                   internal::PlausibleSolver* solver = nullptr) {
  const auto basis = keep.empty() ? hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps)
                                  : MakeSubsetBasis(c.family, c.order, keep, c.theta_h_warp, c.caps);
  Model m;
  m.family = c.family;
  m.order = c.order;
  m.target = c.target;
  m.theta_h_warp = c.theta_h_warp;
  m.caps = basis->degree_caps();
  m.link = c.link;
  m.index = basis->index();
  m.channels = data.channels;
  m.lambda = c.lambda;
  if (c.link == Link::kLog) {
    m.coefficients = internal::LogLinkCv(data, *basis, c.target, setup, use_sigma).FitAll(basis->size(), c.lambda);
    return m;
  }
  const NormalEquations ne = AccumulateNormalEquations(*basis, data.x, TargetValues(data, c.target),
                                                       TargetRowWeights(data, c.target, use_sigma));
  const Eigen::VectorXd penalty =
      (c.lambda * double(data.size())) * PenaltyWeights(basis->index(), Regulariser::kSmoothness);
  m.coefficients = internal::SolvePenalised(ne.G, penalty, ne.B);
  if (plausible) {
    using internal::PlausibleSolver;
    if (solver && solver->Serves(*basis, c.target, max_albedo))
      solver->Constrain(ne.G, penalty, 1.0, &m.coefficients,
                        {solver->Has(0) ? 0 : PlausibleSolver::kLast, PlausibleSolver::kLast});
    else
      internal::ConstrainToPlausible(ne.G, penalty, *basis, c.target, max_albedo, 1.0, &m.coefficients);
  }
  return m;
}

// --- The stages of a selection, in the order SelectModel runs them ---

// The families to score: all given (or all), less the isotropic ones when
// the anisotropy test finds the data anisotropic (recorded in `rep`).
std::vector<hsh::Family> FamiliesToScore(const Measurements& data, const AutoOptions& options, AutoReport* rep) {
  std::vector<hsh::Family> families = options.families.empty() ? hsh::AllFamilies() : options.families;
  if (!options.test_anisotropy) {
    rep->anisotropy_note = "not tested (disabled)";
    return families;
  }
  try {
    AnisotropyOptions ao = options.anisotropy;
    ao.use_sigma = options.use_sigma;
    rep->anisotropy = TestAnisotropy(data, ao);
    rep->anisotropy_tested = true;
  } catch (const hsh::Error& e) {
    rep->anisotropy_note = std::string("not tested (treated as isotropic): ") + e.what();
  }
  if (!rep->anisotropy_tested || !rep->anisotropy.anisotropic) return families;
  const bool any_aniso =
      std::any_of(families.begin(), families.end(), [](hsh::Family f) { return !hsh::IsIsotropic(f); });
  if (!any_aniso) {
    rep->anisotropy_note = "the data are anisotropic but no anisotropic family is a candidate";
    return families;
  }
  std::vector<hsh::Family> keep;
  for (hsh::Family f : families) {
    if (hsh::IsIsotropic(f))
      rep->rejected.push_back({f, "isotropic family, but the data are " + rep->anisotropy.reason});
    else
      keep.push_back(f);
  }
  return keep;
}

// Folds grouped by incidence for gonioreflectometer data (2..30 distinct
// incidences: the score then measures prediction between measured
// incidences), else random 5-fold.
void ChooseFolds(const Measurements& data, const AutoOptions& options, AutoReport* rep) {
  int n_groups = 0;
  (void)IncidenceGroups(data.x, false, &n_groups);
  rep->n_incidences = n_groups;
  if (n_groups >= 2 && n_groups <= 30) {
    rep->fold_kind = FoldKind::kIncidence;
    rep->fold = MakeFolds(data.x, FoldKind::kIncidence, options.max_folds, false, options.seed, &rep->n_folds);
    rep->fold_reason = std::to_string(n_groups) + " distinct incidence directions (<= 30): folds grouped by incidence" +
                       (n_groups <= options.max_folds ? " (leave-one-incidence-out)" : "") +
                       ", so the score measures prediction between measured incidences";
  } else {
    rep->fold_kind = FoldKind::kRandom;
    rep->fold = MakeFolds(data.x, FoldKind::kRandom, 5, false, options.seed, &rep->n_folds);
    rep->fold_reason = std::to_string(n_groups) + " distinct incidence directions: random 5-fold";
  }
}

// The best lambda of the relative grid for the first Pn functions of each
// problem problems[t], t in `active` (order 0 has nothing to penalise:
// lambda 0 only); result[i] for active[i]. Problems with the same lambda
// grid (those sharing one Gram have the same scale) are swept together, on
// one regularisation path per fold (CvProblem::PrefixFoldErrors).
std::vector<Candidate> BestLambdas(const std::vector<internal::CvProblem>& problems, const std::vector<size_t>& active,
                                   const internal::ScoreSetup& setup, int C, hsh::Family family,
                                   const std::vector<Target>& targets, int order, int Pn) {
  const auto& rel = RelativeLambdas();
  std::vector<Candidate> out(active.size());
  std::vector<bool> done(active.size(), false);
  for (size_t i = 0; i < active.size(); ++i) {
    if (done[i]) continue;
    const internal::CvProblem& cv = problems[active[i]];
    const double base = cv.LambdaScale(Pn);
    const bool penalised = cv.penalty_weights().head(Pn).sum() > 0;
    const size_t L = penalised ? rel.size() : 1;
    std::vector<double> lambdas(L);
    for (size_t l = 0; l < L; ++l) lambdas[l] = rel[l] * base;
    std::vector<size_t> same;  // positions in `active` on this grid
    for (size_t j = i; j < active.size(); ++j)
      if (!done[j] && problems[active[j]].LambdaScale(Pn) == base) same.push_back(j);
    std::vector<const internal::CvProblem*> ps;
    for (size_t j : same) ps.push_back(&problems[active[j]]);
    const auto err = internal::CvProblem::PrefixFoldErrors(ps, Pn, lambdas);
    for (size_t g = 0; g < same.size(); ++g) {
      const size_t j = same[g];
      const Target target = targets[active[j]];
      Candidate best{family, target, order, Pn, 0.0, std::numeric_limits<double>::infinity(), 0.0};
      for (size_t l = 0; l < L; ++l) {
        const internal::CvScore s = internal::ScoreOf(setup, C, err[g][l]);
        if (!(s.score < best.score)) continue;
        best = {family, target, order, Pn, lambdas[l], s.score, s.se};
      }
      out[j] = best;
      done[j] = true;
    }
  }
  return out;
}

// One unit of the order scan, scored on one thread: a basis variant
// (family x theta_h warp x degree caps, issue 17) with its nested orders for every
// target, sharing one evaluation of the largest basis at the samples
// (CvProblem::ForTargets).
struct ScoringUnit {
  hsh::Family family;
  double theta_h_warp = 1.0;
  hsh::DegreeCaps caps;
  int max_order = -1;  // the largest order within the size cap
};

// The units of `families` x their caps x their warps, in that order
// (variants with no order within the cap are left out, and so are capped
// variants whose caps remove nothing up to their largest order: the
// uncapped variant has their candidates).
std::vector<ScoringUnit> ScoringUnits(const std::vector<hsh::Family>& families, const AutoOptions& options, int cap) {
  std::vector<ScoringUnit> units;
  for (hsh::Family family : families) {
    for (const hsh::DegreeCaps& caps : CapsOf(family, options)) {
      int max_order = -1;
      for (int n = 0; n <= options.max_order; ++n) {
        if (hsh::BasisSize(family, n, hsh::Part::kReciprocal, caps) > cap) break;
        max_order = n;
      }
      if (max_order < 0 || (caps.any() && !hsh::NormalizedCaps(max_order, caps).any())) continue;
      for (double warp : WarpsOf(family, options)) units.push_back({family, warp, caps, max_order});
    }
  }
  return units;
}

// A unit's candidates: every target x order, each at its best lambda; a
// target's scan stops after kPatience orders that do not beat its best
// score.
// *stopped (when given): whether every target's scan stopped by the
// patience rule before unit.max_order.
std::vector<Candidate> ScoreUnit(const Measurements& data, const ScoringUnit& unit, const internal::ScoreSetup& setup,
                                 const AutoOptions& options, bool* stopped = nullptr) {
  std::vector<Candidate> out;
  const auto basis = hsh::MakeBasis(unit.family, unit.max_order, hsh::Part::kReciprocal, unit.theta_h_warp, unit.caps);
  const std::vector<internal::CvProblem> problems =
      internal::CvProblem::ForTargets(data, *basis, options.targets, setup, options.use_sigma);
  // The targets' scans side by side, order by order (so that they share
  // each order's paths), each stopping on its own; the candidates are
  // returned target by target.
  const size_t T = options.targets.size();
  std::vector<std::vector<Candidate>> per_target(T);
  std::vector<double> family_best(T, std::numeric_limits<double>::infinity());
  std::vector<int> misses(T, 0);
  for (int order = 0; order <= unit.max_order; ++order) {
    std::vector<size_t> active;
    for (size_t t = 0; t < T; ++t)
      if (misses[t] < kPatience) active.push_back(t);
    if (active.empty()) break;
    // Orders where the caps remove nothing are the uncapped variant's.
    if (unit.caps.any() && !hsh::NormalizedCaps(order, unit.caps).any()) continue;
    const std::vector<Candidate> best = BestLambdas(problems, active, setup, data.n_channels(), unit.family,
                                                    options.targets, order, basis->size_at_order(order));
    for (size_t i = 0; i < active.size(); ++i) {
      const size_t t = active[i];
      Candidate c = best[i];
      c.theta_h_warp = unit.theta_h_warp;
      c.caps = hsh::NormalizedCaps(order, unit.caps);
      per_target[t].push_back(c);
      if (c.score < family_best[t]) {
        family_best[t] = c.score;
        misses[t] = 0;
      } else {
        ++misses[t];
      }
    }
  }
  for (auto& c : per_target) out.insert(out.end(), c.begin(), c.end());
  if (stopped) *stopped = std::all_of(misses.begin(), misses.end(), [](int m) { return m >= kPatience; });
  return out;
}

// The probe of a unit (ScoreCandidates): its orders of at most
// kProbeFunctions functions; none when its smallest order is larger.
constexpr int kProbeFunctions = 100;
std::optional<ScoringUnit> ProbeOf(const ScoringUnit& unit) {
  ScoringUnit probe = unit;
  probe.max_order = -1;
  for (int n = 0; n <= unit.max_order; ++n) {
    if (hsh::BasisSize(unit.family, n, hsh::Part::kReciprocal, unit.caps) > kProbeFunctions) break;
    probe.max_order = n;
  }
  if (probe.max_order < 0) return std::nullopt;
  return probe;
}

// Every basis variant x target x order up to the size cap (ScoreUnit), the
// units spread over `options.threads` workers (largest first). BLAS runs
// single-threaded inside, and each unit's result goes to its own slot,
// joined in the units' order: the candidates are the same, bit for bit,
// for any number of threads.
std::vector<Candidate> ScoreCandidates(const Measurements& data, const std::vector<hsh::Family>& families,
                                       const internal::ScoreSetup& setup, const AutoOptions& options, int cap,
                                       AutoReport* rep) {
  const std::vector<ScoringUnit> units = ScoringUnits(families, options, cap);
  std::vector<size_t> by_cost(units.size());
  std::iota(by_cost.begin(), by_cost.end(), size_t{0});
  std::stable_sort(by_cost.begin(), by_cost.end(), [&](size_t a, size_t b) {
    return hsh::BasisSize(units[a].family, units[a].max_order, hsh::Part::kReciprocal, units[a].caps) >
           hsh::BasisSize(units[b].family, units[b].max_order, hsh::Part::kReciprocal, units[b].caps);
  });
  std::vector<std::vector<Candidate>> per_unit(units.size());
  const int threads = options.threads > 0 ? options.threads : WorkerThreads();
  // Screening (options.screen_ratio > 0, model_selection.h): every unit's
  // probe first; the units whose probe is complete (the scan stopped, or
  // no larger order) or scores worse than screen_ratio x the best probe
  // keep the probe's candidates; the others are scored in full.
  std::vector<bool> full(units.size(), true);
  if (options.screen_ratio > 0) {
    std::vector<std::optional<ScoringUnit>> probes(units.size());
    std::vector<char> complete(units.size(), 0);
    for (size_t u = 0; u < units.size(); ++u) probes[u] = ProbeOf(units[u]);
    internal::ParallelFor(static_cast<int>(by_cost.size()), threads, [&](int i) {
      const size_t u = by_cost[static_cast<size_t>(i)];
      if (!probes[u]) return;
      bool stopped = false;
      per_unit[u] = ScoreUnit(data, *probes[u], setup, options, &stopped);
      complete[u] = stopped || probes[u]->max_order == units[u].max_order;
    });
    double best = std::numeric_limits<double>::infinity();
    for (const auto& cs : per_unit)
      for (const Candidate& c : cs) best = std::min(best, c.score);
    for (size_t u = 0; u < units.size(); ++u) {
      if (!probes[u] || per_unit[u].empty()) continue;  // no evidence: scored in full
      double unit_best = std::numeric_limits<double>::infinity();
      for (const Candidate& c : per_unit[u]) unit_best = std::min(unit_best, c.score);
      full[u] = !complete[u] && !(unit_best > options.screen_ratio * best);
      if (!complete[u] && !full[u]) {
        Candidate v = per_unit[u].front();
        v.caps = units[u].caps;
        std::ostringstream os;
        os.precision(3);
        os << hsh::ToString(v.family) << VariantText(v) << " (probe to order " << probes[u]->max_order << ", "
           << unit_best / best << " x the best probe)";
        rep->screened.push_back(os.str());
      }
    }
  }
  internal::ParallelFor(static_cast<int>(by_cost.size()), threads, [&](int i) {
    const size_t u = by_cost[static_cast<size_t>(i)];
    if (full[u]) per_unit[u] = ScoreUnit(data, units[u], setup, options);
  });
  std::vector<Candidate> out;
  for (auto& c : per_unit) out.insert(out.end(), c.begin(), c.end());
  return out;
}

// The log link (model_selection.h): the options.log_link_candidates best
// half/difference candidates of the identity ones `scored` (sorted by
// score), scored with the
// log link at lambda 0; the finite ones are returned. Their count and cost
// go to `rep`.
std::vector<Candidate> ScoreLogLinks(const Measurements& data, const std::vector<Candidate>& scored,
                                     const internal::ScoreSetup& setup, const AutoOptions& options, AutoReport* rep) {
  std::vector<Candidate> out;
  if (std::find(options.links.begin(), options.links.end(), Link::kLog) == options.links.end()) return out;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Candidate& c : scored) {
    if (rep->n_log_link_scored >= options.log_link_candidates) break;
    if (c.n_coefficients < 2) continue;  // exp of a constant is a constant: nothing to gain
    if (!hsh::IsHalfDiff(c.family)) continue;  // the link is for lobes in theta_h (model_selection.h)
    const auto basis = hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps);
    Candidate l = c;
    l.link = Link::kLog;
    l.lambda = 0;
    try {
      const internal::LogLinkCv cv(data, *basis, c.target, setup, options.use_sigma);
      const internal::CvScore s = internal::ScoreOf(setup, data.n_channels(), cv.PrefixFoldErrors(basis->size(), 0.0));
      l.score = s.score;
      l.score_se = s.se;
    } catch (const hsh::Error&) {
      continue;  // nowhere positive, or Ceres failed: not a candidate
    }
    ++rep->n_log_link_scored;
    if (std::isfinite(l.score) && std::isfinite(l.score_se)) out.push_back(l);
  }
  rep->log_link_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// Candidates by the one-SE preference: by size, then score, then the less
// warped, then the identity link.
std::vector<Candidate> BySize(std::vector<Candidate> c) {
  std::stable_sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) {
    if (a.n_coefficients != b.n_coefficients) return a.n_coefficients < b.n_coefficients;
    if (a.score != b.score) return a.score < b.score;
    if (a.theta_h_warp != b.theta_h_warp) return a.theta_h_warp > b.theta_h_warp;
    if (a.caps.any() != b.caps.any()) return !a.caps.any();
    return a.link == Link::kIdentity && b.link != Link::kIdentity;
  });
  return c;
}

// The one-SE rule: the smallest candidate whose score is within one standard
// error of the best.
Candidate OneStandardErrorChoice(const std::vector<Candidate>& by_size, const Candidate& best) {
  for (const Candidate& c : by_size)
    if (c.score <= best.score + best.score_se) return c;
  return best;
}

// What the stability checks judge a candidate by (model_selection.h).
class PhysicsJudge {
 public:
  // `fit_albedo` > 0: the models are fitted under the plausibility
  // constraints with that albedo bound, as a plausible final fit is;
  // 0: unconstrained.
  // `solver`: the constrained fits' solver when it serves their basis.
  PhysicsJudge(const Measurements& data, const internal::ScoreSetup& setup, const AutoOptions& options,
               double albedo_limit, double fit_albedo = 0, internal::PlausibleSolver* solver = nullptr)
      : data_(data), setup_(setup), options_(options), fmax_(setup.f.cwiseAbs().maxCoeff()),
        albedo_limit_(albedo_limit), fit_albedo_(fit_albedo), solver_(solver) {}
  // The checks of c (its functions `keep`, empty: all) fitted on all samples.
  PhysicalCheck Check(const Candidate& c, const std::vector<hsh::BasisIndex>& keep = {}) const {
    return CheckPhysics(
        FitCandidate(data_, setup_, c, options_.use_sigma, fit_albedo_ > 0, fit_albedo_, keep, solver_), data_);
  }
  bool Passes(const PhysicalCheck& p) const {
    return p.min_value >= -options_.max_negative * fmax_ && p.albedo_max <= albedo_limit_ &&
           p.far_max_ratio <= options_.max_far_ratio;
  }
  // The smallest of the first kMaxPhysicsTries candidates of `by_size` that
  // `eligible` admits and that passes the checks, with its checks.
  template <class Eligible>
  std::optional<std::pair<Candidate, PhysicalCheck>> SmallestPassing(const std::vector<Candidate>& by_size,
                                                                     const Eligible& eligible) const {
    int tries = 0;
    for (const Candidate& c : by_size) {
      if (!eligible(c)) continue;
      if (tries++ >= kMaxPhysicsTries) break;
      const PhysicalCheck p = Check(c);
      if (Passes(p)) return std::make_pair(c, p);
    }
    return std::nullopt;
  }

 private:
  const Measurements& data_;
  const internal::ScoreSetup& setup_;
  const AutoOptions& options_;
  double fmax_, albedo_limit_, fit_albedo_;
  internal::PlausibleSolver* solver_;
};

std::string PhysicsText(const PhysicalCheck& p) {
  std::ostringstream os;
  os.precision(3);
  os << "min f " << p.min_value << " sr^-1, albedo max " << p.albedo_max << ", far from the samples up to "
     << p.far_max_ratio << " x the largest measured value";
  return os.str();
}

// The albedo bound of a plausible fit: 1, or the data's own level when it
// is higher (uncalibrated or retro-reflective data are not forced below it).
double PlausibleAlbedo(const Stability& st) { return std::max(1.0, st.data_albedo); }

// The albedo the data's own level implies, max over channels of pi c with c
// the least-squares constant of the cos-weighted quantity g = f cos theta_i
// cos theta_o (model g = c cos theta_i cos theta_o):
//   c = sum_s w_s f_s / sum_s w_s,   w_s = (cos theta_i cos theta_o)^2
// (a constant f = rho / pi gives rho at every incidence); with sigmas
// weighting the fit, w_s = 1 / sigma_s^2 (sigma of g is sigma cos cos).
// Not the plain mean of f: one grazing sample near a sharp lobe's peak
// (f 3340 sr^-1 among 3e4 whose mean is 0.2) set that to 1.08 where the
// lobe's albedo stays below 0.9, and the plausible fit's bound with it.
double DataAlbedo(const Measurements& data, bool use_sigma) {
  const bool by_sigma = use_sigma && data.sigma.size() > 0;
  double albedo = 0;
  for (int ch = 0; ch < data.n_channels(); ++ch) {
    double sw = 0, swf = 0;
    for (Eigen::Index s = 0; s < data.size(); ++s) {
      const double cc = std::cos(data.x.theta_i[s]) * std::cos(data.x.theta_o[s]);
      const double sigma = by_sigma ? data.sigma(s, data.sigma.cols() == 1 ? 0 : ch) : 0;
      const double w = by_sigma ? 1 / (sigma * sigma) : cc * cc;
      sw += w;
      swf += w * data.value(s, ch);
    }
    if (sw > 0) albedo = std::max(albedo, hsh::kPi * swf / sw);
  }
  return albedo;
}

// Stability (model_selection.h): is anything supported, and is the choice
// physically plausible? Returns the verdict and sets *chosen to the choice
// that the checks lead to.
Stability CheckStability(const Measurements& data, const internal::ScoreSetup& setup,
                         const std::vector<Candidate>& by_size, const AutoReport& rep, const AutoOptions& options,
                         Candidate* chosen) {
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  Stability st;
  st.checked = true;
  double z = 0;
  for (Eigen::Index s = 0; s < S; ++s)
    for (int ch = 0; ch < C; ++ch) z += std::pow(setup.f(s, ch) * setup.inv_d(s, ch), 2);
  st.zero_score = std::sqrt(z / (double(setup.n_scored) * C));
  st.supported = rep.best.score + rep.best.score_se < st.zero_score;
  st.data_albedo = DataAlbedo(data, options.use_sigma);
  st.albedo_limit = std::max(options.max_albedo, options.max_albedo * st.data_albedo);
  // The order is judged unconstrained, also for a plausible fit: a model
  // that is plausible only when constrained has too few functions for the
  // data (the constraints bend it where the data say otherwise, and its
  // held-out error shows it); the constraints then fix what is left in the
  // final fit and in pruning.
  const PhysicsJudge judge(data, setup, options, st.albedo_limit);
  const double threshold = rep.best.score + rep.best.score_se;

  const std::string held = rep.fold_kind == FoldKind::kIncidence ? "incidences" : "samples";
  const PhysicalCheck first = judge.Check(*chosen);
  st.physics_checked = true;
  st.physics_pass = judge.Passes(first);
  st.physics = first;
  std::ostringstream why;
  if (!st.supported) {
    why << "the data cannot support a high order: no candidate predicts held-out " << held
        << " significantly better than f = 0 (best " << Name(rep.best) << ": CV rel_rms " << internal::Percent(rep.best.score)
        << " +- " << internal::Percent(rep.best.score_se) << ", f = 0: " << internal::Percent(st.zero_score) << ")";
    if (const auto found = judge.SmallestPassing(by_size, [](const Candidate&) { return true; })) {
      *chosen = found->first;
      st.physics = found->second;
      st.physics_pass = true;
      why << "; chose the smallest model that passes the physical checks, " << Name(*chosen);
    } else {
      *chosen = by_size.front();
      why << "; none of the " << std::min<int>(kMaxPhysicsTries, static_cast<int>(by_size.size()))
          << " smallest candidates passes the physical checks, chose the smallest, " << Name(*chosen);
      st.physics = judge.Check(*chosen);
      st.physics_pass = judge.Passes(st.physics);
    }
    st.fallback = true;
  } else if (!st.physics_pass) {
    why << "the one-SE choice " << Name(*chosen) << " fails the physical checks (" << PhysicsText(first) << ")";
    const Candidate one_se = *chosen;
    const auto found = judge.SmallestPassing(by_size, [&](const Candidate& x) {
      return x.score <= threshold && !SameModel(x, one_se);
    });
    if (found) {
      *chosen = found->first;
      st.physics = found->second;
      st.physics_pass = true;
      st.fallback = true;
      why << "; chose the smallest candidate within one standard error that passes them, " << Name(*chosen);
    } else {
      why << "; no candidate within one standard error passes them, so the choice stands: the data cannot "
             "support a model of this accuracy that is also physical where it was not scored";
    }
  }
  st.verdict = why.str();
  return st;
}

// The constrained solver of candidate c's functions `keep` (empty: all, its
// own basis) under the albedo bound.
std::shared_ptr<internal::OwnedPlausibleSolver> SolverOf(const Candidate& c, const std::vector<hsh::BasisIndex>& keep,
                                                         double max_albedo) {
  return std::make_shared<internal::OwnedPlausibleSolver>(
      keep.empty() ? hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps)
                   : MakeSubsetBasis(c.family, c.order, keep, c.theta_h_warp, c.caps),
      c.target, max_albedo);
}

// The CV score (selection folds) of the functions of `solver`'s basis
// (candidate c's) fitted under the plausibility constraints in every fold,
// as the final fit is: the folds in order, each warm-started from the one
// before and recorded in its own slot (plausible_fit.h), where the final
// fit's validation of the same folds starts.
internal::CvScore PlausibleScore(const internal::CvProblem& cv, const internal::ScoreSetup& setup, const Candidate& c,
                                 internal::OwnedPlausibleSolver* solver, int n_channels) {
  using internal::PlausibleSolver;
  const FoldCoefficientAdjust constrain = [&](int k, const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty,
                                              Eigen::MatrixXd* coef) {
    solver->solver.Constrain(G, penalty, 1.0, coef, {k == 0 ? PlausibleSolver::kLast : k - 1, k});
  };
  return internal::ScoreOf(setup, n_channels,
                           cv.FoldErrors(cv.ColumnsOf(solver->basis->index()), c.lambda, constrain));
}

// Undoes a pruning: every function of c.
void KeepAll(const Candidate& c, Pruning* p) {
  p->kept = hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps)->index();
  p->n_after = p->n_before;
  p->score_after = p->score_before;
  p->score_se_after = p->score_se_before;
}

// Pruning of the chosen order (or, without pruning, every function of it).
// The pruned model is judged as it will be fitted: a pruned model that fails
// the physical checks where the whole order passed them is not taken, nor,
// for a plausible fit, one whose constrained CV score is worse than the
// whole order's constrained score (by more than the pruning tolerance):
// pruning decides by unconstrained scores, and the constraints can cost a
// pruned model more. The verdict says which was kept and why.
void PruneChoice(const Measurements& data, const internal::ScoreSetup& setup, const AutoOptions& options,
                 AutoReport* rep) {
  const Candidate& c = rep->chosen;
  if (options.prune && c.n_coefficients > 1 && c.link == Link::kIdentity) {
    PruningOptions po = options.pruning;
    po.use_sigma = options.use_sigma;
    po.score_max_theta = options.score_max_theta;
    po.theta_h_warp = c.theta_h_warp;
    po.caps = c.caps;
    rep->pruning = PruneCoefficients(data, c.family, c.order, c.target, c.lambda, rep->fold, rep->n_folds, po);
    rep->pruned = true;
    const Stability& st = rep->stability;
    Pruning& p = rep->pruning;
    if (p.n_after == p.n_before) return;
    std::shared_ptr<internal::OwnedPlausibleSolver> all_solver;  // of every function, when plausible
    if (rep->plausible) {
      const auto full = hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps);
      const internal::CvProblem cv(data, *full, c.target, setup, options.use_sigma);  // both scores' folds
      // The two scores are independent: one on each core (each its folds in
      // order), the same results on any number of threads.
      all_solver = SolverOf(c, {}, rep->max_albedo);
      const auto pruned_solver = SolverOf(c, p.kept, rep->max_albedo);
      internal::CvScore scores_of[2];
      internal::ParallelFor(2, options.threads > 0 ? options.threads : WorkerThreads(), [&](int i) {
        scores_of[i] = PlausibleScore(cv, setup, c, (i == 0 ? all_solver : pruned_solver).get(), data.n_channels());
      });
      const internal::CvScore all = scores_of[0], pruned = scores_of[1];
      const std::string scores = "constrained CV rel_rms " + internal::Percent(pruned.score) + " +- " +
                                 internal::Percent(pruned.se) + " with " + std::to_string(p.n_after) +
                                 " functions, " + internal::Percent(all.score) + " +- " + internal::Percent(all.se) +
                                 " with all " + std::to_string(p.n_before);
      if (pruned.score > all.score + po.tolerance_se * all.se) {
        rep->pruning_verdict = "the pruned model predicts worse under the plausibility constraints (" + scores +
                               "): kept all " + std::to_string(p.n_before) + " functions of " + Name(c);
        KeepAll(c, &p);
        rep->work = all_solver;  // FitChosen's
        return;
      }
      rep->pruning_verdict = "pruned under the plausibility constraints too (" + scores + ")";
      rep->work = pruned_solver;
    }
    if (st.physics_checked && st.physics_pass) {
      const PhysicsJudge judge(data, setup, options, st.albedo_limit, rep->plausible ? rep->max_albedo : 0.0,
                               rep->work ? &rep->work->solver : nullptr);
      const PhysicalCheck pc = judge.Check(c, p.kept);
      const std::string sep = rep->pruning_verdict.empty() ? "" : "; ";
      if (judge.Passes(pc)) {
        rep->pruning_verdict += sep + "the pruned model passes the physical checks (" + PhysicsText(pc) + ")";
      } else {
        rep->pruning_verdict += sep + "the pruned model (" + std::to_string(p.n_after) +
                                " functions) fails the physical checks (" + PhysicsText(pc) + "): kept all " +
                                std::to_string(p.n_before) + " functions of " + Name(c);
        KeepAll(c, &p);
        rep->work = all_solver;
      }
    }
    return;
  }
  const auto basis = hsh::MakeBasis(c.family, c.order, hsh::Part::kReciprocal, c.theta_h_warp, c.caps);
  rep->pruning.kept = basis->index();
  rep->pruning.n_before = rep->pruning.n_after = basis->size();
  rep->pruning.score_before = rep->pruning.score_after = c.score;
  rep->pruning.score_se_before = rep->pruning.score_se_after = c.score_se;
}

}  // namespace

std::string AutoOptions::Invalid() const {
  if (targets.empty()) return "targets is empty";
  if (max_order < 0 || max_order > hsh::kMaxOrder) return "max_order must be in [0, " + std::to_string(hsh::kMaxOrder) + "]";
  if (max_coefficients < 1) return "max_coefficients must be >= 1";
  if (max_folds < 2) return "max_folds must be >= 2";
  if (threads < 0) return "threads must be >= 0";
  if (!(score_max_theta > 0 && score_max_theta <= 0.5 * hsh::kPi)) return "score_max_theta must be in (0, pi/2] radians";
  if (!(max_negative >= 0) || !(max_albedo > 0) || !(max_far_ratio > 0))
    return "max_negative must be >= 0, max_albedo and max_far_ratio > 0";
  if (theta_h_warps.empty()) return "theta_h_warps is empty";
  for (double g : theta_h_warps)
    if (!(g > 0 && g <= 1)) return "theta_h_warps must be in (0, 1] (got " + std::to_string(g) + ")";
  if (halfdiff_caps.empty()) return "halfdiff_caps is empty (no caps: {{-1, -1}})";
  for (const hsh::DegreeCaps& c : halfdiff_caps)
    if (c.theta_d < -1 || c.phi_d < -1) return "halfdiff_caps must be -1 (none) or >= 0";
  if (std::find(links.begin(), links.end(), Link::kIdentity) == links.end())
    return "links must include identity (the log-linked candidates are the best identity ones)";
  if (log_link_candidates < 0) return "log_link_candidates must be >= 0";
  if (!(screen_ratio == 0 || screen_ratio >= 1)) return "screen_ratio must be 0 (no screening) or >= 1";
  return "";
}

AutoReport SelectModel(const Measurements& data, const AutoOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("SelectModel: AutoOptions: " + why);
  data.Validate("SelectModel: measurements");
  AutoReport rep;
  const Eigen::Index S = data.size();
  const std::vector<hsh::Family> families = FamiliesToScore(data, options, &rep);
  ChooseFolds(data, options, &rep);
  const internal::ScoreSetup setup = internal::MakeScoreSetup(data, rep.fold, rep.n_folds, options.score_max_theta);
  rep.n_scored = setup.n_scored;
  const int cap = static_cast<int>(std::min<Eigen::Index>(options.max_coefficients, std::max<Eigen::Index>(S / 4, 1)));

  if (std::any_of(families.begin(), families.end(), [](hsh::Family f) { return hsh::IsHalfDiff(f); }))
    rep.theta_h_warps = options.theta_h_warps;
  rep.candidates = ScoreCandidates(data, families, setup, options, cap, &rep);
  if (rep.candidates.empty())
    throw hsh::Error("model selection: no candidate fits in " + std::to_string(cap) + " coefficients (" +
                     std::to_string(S) + " samples)");
  const auto by_score = [](const Candidate& a, const Candidate& b) { return a.score < b.score; };
  std::stable_sort(rep.candidates.begin(), rep.candidates.end(), by_score);
  for (const Candidate& l : ScoreLogLinks(data, rep.candidates, setup, options, &rep)) rep.candidates.push_back(l);
  std::stable_sort(rep.candidates.begin(), rep.candidates.end(), by_score);
  rep.best = rep.candidates.front();
  const std::vector<Candidate> by_size = BySize(rep.candidates);
  rep.chosen = OneStandardErrorChoice(by_size, rep.best);
  rep.plausible = options.plausible;
  if (options.check_stability) {
    rep.stability = CheckStability(data, setup, by_size, rep, options, &rep.chosen);
    rep.max_albedo = PlausibleAlbedo(rep.stability);
  }
  PruneChoice(data, setup, options, &rep);
  if (rep.chosen.link != Link::kIdentity) rep.plausible = false;  // positive by construction, not constrained
  rep.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace hshfit
