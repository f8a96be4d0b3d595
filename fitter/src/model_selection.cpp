#include "hshfit/model_selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "cv_problem.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/regularisation.h"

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

std::string Pct(double v) {
  std::ostringstream os;
  os.precision(3);
  os << 100 * v << " %";
  return os.str();
}

std::string Name(const Candidate& c) {
  return hsh::ToString(c.family) + " order " + std::to_string(c.order) + " " + ToString(c.target) + " (" +
         std::to_string(c.n_coefficients) + " coefficients)";
}

// The candidate fitted on all samples, as a model for the physical checks.
Model FitCandidate(const Measurements& data, const internal::ScoreSetup& setup, const Candidate& c, bool use_sigma) {
  const auto basis = hsh::MakeBasis(c.family, c.order);
  const internal::CvProblem cv(data, *basis, c.target, setup, use_sigma);
  Model m;
  m.family = c.family;
  m.order = c.order;
  m.target = c.target;
  m.index = basis->index();
  m.channels = data.channels;
  m.lambda = c.lambda;
  m.coefficients = cv.FitAll(internal::FirstColumns(basis->size()), c.lambda);
  return m;
}

}  // namespace

std::string AutoOptions::Invalid() const {
  if (targets.empty()) return "targets is empty";
  if (max_order < 0 || max_order > hsh::kMaxOrder) return "max_order must be in [0, " + std::to_string(hsh::kMaxOrder) + "]";
  if (max_coefficients < 1) return "max_coefficients must be >= 1";
  if (max_folds < 2) return "max_folds must be >= 2";
  if (!(score_max_theta > 0 && score_max_theta <= 0.5 * hsh::kPi)) return "score_max_theta must be in (0, pi/2] radians";
  if (!(max_negative >= 0) || !(max_albedo > 0) || !(max_far_ratio > 0))
    return "max_negative must be >= 0, max_albedo and max_far_ratio > 0";
  return "";
}

AutoReport SelectModel(const Measurements& data, const AutoOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("SelectModel: AutoOptions: " + why);
  data.Validate("SelectModel: measurements");
  AutoReport rep;
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  std::vector<hsh::Family> families = options.families.empty() ? hsh::AllFamilies() : options.families;

  // Anisotropy: anisotropic data reject the isotropic families.
  if (options.test_anisotropy) {
    try {
      AnisotropyOptions ao = options.anisotropy;
      ao.use_sigma = options.use_sigma;
      rep.anisotropy = TestAnisotropy(data, ao);
      rep.anisotropy_tested = true;
    } catch (const hsh::Error& e) {
      rep.anisotropy_note = std::string("not tested (treated as isotropic): ") + e.what();
    }
    const bool any_aniso = std::any_of(families.begin(), families.end(), [](hsh::Family f) { return !hsh::IsIsotropic(f); });
    if (rep.anisotropy_tested && rep.anisotropy.anisotropic) {
      if (any_aniso) {
        std::vector<hsh::Family> keep;
        for (hsh::Family f : families) {
          if (hsh::IsIsotropic(f))
            rep.rejected.push_back({f, "isotropic family, but the data are " + rep.anisotropy.reason});
          else
            keep.push_back(f);
        }
        families = keep;
      } else {
        rep.anisotropy_note = "the data are anisotropic but no anisotropic family is a candidate";
      }
    }
  } else {
    rep.anisotropy_note = "not tested (disabled)";
  }

  // Folds.
  int n_groups = 0;
  (void)IncidenceGroups(data.x, false, &n_groups);
  rep.n_incidences = n_groups;
  if (n_groups >= 2 && n_groups <= 30) {
    rep.fold_kind = FoldKind::kIncidence;
    rep.fold = MakeFolds(data.x, FoldKind::kIncidence, options.max_folds, false, options.seed, &rep.n_folds);
    rep.fold_reason = std::to_string(n_groups) + " distinct incidence directions (<= 30): folds grouped by incidence" +
                      (n_groups <= options.max_folds ? " (leave-one-incidence-out)" : "") +
                      ", so the score measures prediction between measured incidences";
  } else {
    rep.fold_kind = FoldKind::kRandom;
    rep.fold = MakeFolds(data.x, FoldKind::kRandom, 5, false, options.seed, &rep.n_folds);
    rep.fold_reason = std::to_string(n_groups) + " distinct incidence directions: random 5-fold";
  }
  const internal::ScoreSetup setup = internal::MakeScoreSetup(data, rep.fold, rep.n_folds, options.score_max_theta);
  rep.n_scored = setup.n_scored;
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
      const internal::CvProblem cv(data, *basis, target, setup, options.use_sigma);
      double family_best = std::numeric_limits<double>::infinity();
      int misses = 0;
      for (int order = 0; order <= n_max && misses < kPatience; ++order) {
        const int Pn = basis->size_at_order(order);
        const double base = cv.LambdaScale(Pn);
        const auto& rel = RelativeLambdas();
        const bool penalised = cv.penalty_weights().head(Pn).sum() > 0;
        const size_t L = penalised ? rel.size() : 1;  // order 0: nothing to penalise
        std::vector<double> lambdas(L);
        for (size_t l = 0; l < L; ++l) lambdas[l] = rel[l] * base;
        const auto err = cv.PrefixFoldErrors(Pn, lambdas);
        Candidate best;
        best.score = std::numeric_limits<double>::infinity();
        for (size_t l = 0; l < L; ++l) {
          const internal::CvScore s = internal::ScoreOf(setup, C, err[l]);
          if (!(s.score < best.score)) continue;
          best.family = family;
          best.target = target;
          best.order = order;
          best.n_coefficients = Pn;
          best.lambda = lambdas[l];
          best.score = s.score;
          best.score_se = s.se;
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
  // Candidates by the one-SE preference: within the threshold first, by
  // size then score; then the rest by size then score.
  std::vector<Candidate> by_size = rep.candidates;
  std::stable_sort(by_size.begin(), by_size.end(), [](const Candidate& a, const Candidate& b) {
    return a.n_coefficients != b.n_coefficients ? a.n_coefficients < b.n_coefficients : a.score < b.score;
  });
  rep.chosen = rep.best;
  for (const Candidate& c : by_size)
    if (c.score <= threshold) {
      rep.chosen = c;
      break;
    }

  // Stability: is anything supported, and is the choice physically plausible?
  if (options.check_stability) {
    Stability& st = rep.stability;
    st.checked = true;
    double z = 0;
    for (Eigen::Index s = 0; s < S; ++s)
      for (int ch = 0; ch < C; ++ch) z += std::pow(setup.f(s, ch) * setup.inv_d(s, ch), 2);
    st.zero_score = std::sqrt(z / (double(setup.n_scored) * C));
    st.supported = rep.best.score + rep.best.score_se < st.zero_score;
    const double fmax = setup.f.cwiseAbs().maxCoeff();
    // The albedo the data's own level implies: that of their least-squares
    // constant (brdf target).
    {
      Candidate c0;
      c0.family = hsh::Family::kIsotropicHsh;
      c0.target = Target::kBrdf;
      c0.order = 0;
      c0.n_coefficients = 1;
      st.data_albedo = CheckPhysics(FitCandidate(data, setup, c0, options.use_sigma), data).albedo_max;
    }
    st.albedo_limit = std::max(options.max_albedo, options.max_albedo * st.data_albedo);
    auto passes = [&](const Candidate& c, PhysicalCheck* out) {
      const PhysicalCheck p = CheckPhysics(FitCandidate(data, setup, c, options.use_sigma), data);
      if (out) *out = p;
      return p.min_value >= -options.max_negative * fmax && p.albedo_max <= st.albedo_limit &&
             p.far_max_ratio <= options.max_far_ratio;
    };
    // The smallest of the first kMaxPhysicsTries eligible candidates (by size)
    // that passes the physical checks becomes the choice; nullptr if none.
    auto smallest_passing = [&](const auto& eligible) -> const Candidate* {
      int tries = 0;
      for (const Candidate& c : by_size) {
        if (!eligible(c)) continue;
        if (tries++ >= kMaxPhysicsTries) break;
        PhysicalCheck p;
        if (passes(c, &p)) {
          rep.chosen = c;
          st.physics = p;
          st.physics_pass = true;
          return &c;
        }
      }
      return nullptr;
    };
    auto physics_text = [&](const PhysicalCheck& p) {
      std::ostringstream os;
      os.precision(3);
      os << "min f " << p.min_value << " sr^-1, albedo max " << p.albedo_max << ", far from the samples up to "
         << p.far_max_ratio << " x the largest measured value";
      return os.str();
    };
    const std::string held = rep.fold_kind == FoldKind::kIncidence ? "incidences" : "samples";
    PhysicalCheck first;
    st.physics_checked = true;
    st.physics_pass = passes(rep.chosen, &first);
    st.physics = first;
    std::ostringstream why;
    if (!st.supported) {
      why << "the data cannot support a high order: no candidate predicts held-out " << held
          << " significantly better than f = 0 (best " << Name(rep.best) << ": CV rel_rms " << Pct(rep.best.score)
          << " +- " << Pct(rep.best.score_se) << ", f = 0: " << Pct(st.zero_score) << ")";
      const Candidate* c = smallest_passing([](const Candidate&) { return true; });
      if (c) {
        why << "; chose the smallest model that passes the physical checks, " << Name(*c);
      } else {
        rep.chosen = by_size.front();
        why << "; none of the " << std::min<int>(kMaxPhysicsTries, static_cast<int>(by_size.size()))
            << " smallest candidates passes the physical checks, chose the smallest, " << Name(rep.chosen);
        st.physics_pass = passes(rep.chosen, &st.physics);
      }
      st.fallback = true;
    } else if (!st.physics_pass) {
      why << "the one-SE choice " << Name(rep.chosen) << " fails the physical checks (" << physics_text(first) << ")";
      const Candidate chosen = rep.chosen;
      const Candidate* c = smallest_passing([&](const Candidate& x) {
        return x.score <= threshold && !(x.family == chosen.family && x.order == chosen.order && x.target == chosen.target);
      });
      if (c) {
        st.fallback = true;
        why << "; chose the smallest candidate within one standard error that passes them, " << Name(*c);
      }
      if (!c)
        why << "; no candidate within one standard error passes them, so the choice stands: the data cannot "
               "support a model of this accuracy that is also physical where it was not scored";
    }
    st.verdict = why.str();
  }

  // Pruning of the chosen order.
  if (options.prune && rep.chosen.n_coefficients > 1) {
    PruningOptions po = options.pruning;
    po.use_sigma = options.use_sigma;
    po.score_max_theta = options.score_max_theta;
    rep.pruning = PruneCoefficients(data, rep.chosen.family, rep.chosen.order, rep.chosen.target, rep.chosen.lambda,
                                    rep.fold, rep.n_folds, po);
    rep.pruned = true;
  } else {
    const auto basis = hsh::MakeBasis(rep.chosen.family, rep.chosen.order);
    rep.pruning.kept = basis->index();
    rep.pruning.n_before = rep.pruning.n_after = basis->size();
    rep.pruning.score_before = rep.pruning.score_after = rep.chosen.score;
    rep.pruning.score_se_before = rep.pruning.score_se_after = rep.chosen.score_se;
  }
  rep.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace hshfit
