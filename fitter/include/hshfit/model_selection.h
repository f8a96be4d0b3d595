// Model selection: the smallest model the data supports (`hshfit fit --auto`).
//
// Candidates are every family (all isotropic families; anisotropic ones too
// unless the data are declared isotropic), the fitted quantities of
// AutoOptions::targets (brdf and brdf-coscos-soft by default: brdf-coscos
// with a finite f at the horizon, model.h; brdf-coscos's albedo grows as
// 1 / cos theta_i there unless the fit ties g to 0 on the horizon, which
// cost a constrained fit 2.5-3x in held-out error on Cook-Torrance lobes,
// docs/FITTER.md "The soft cosine target") and every order up to a size
// cap, each with the smoothness
// penalty at the best lambda of a grid (lambda = 0 included). Each candidate
// is scored by cross-validation:
//   score = held-out rel_rms = sqrt(mean_s ((f_hat_s - f_s) / d_s)^2),
//   d_s = max(|f_s|, 0.01 mean |f|) (so near-zero values cannot dominate),
// in BRDF units whatever the fitted quantity, with per-fold standard errors,
// over the held-out samples with theta_i, theta_o <= score_max_theta (85
// degrees by default: near grazing microfacet BRDFs are unbounded, and
// models of f cos t_i cos t_o are divided by a vanishing factor, so a few
// samples there would decide every comparison, CONVENTIONS 5). All samples
// are used for training. Measured (docs/MODEL_SELECTION.md): with 90 degrees
// the scores of uniform Cook-Torrance data are set by grazing samples (19 %
// for the best; with brdf-coscos every score was ~0.34 and a constant won);
// with 80 degrees NIST PTFE selects a smaller model that extrapolates worse
// to its 80-82 degree samples (LOIO 1.41 % against 1.20 %); 85 degrees gives
// sensible choices on both.
// The chosen model is the smallest (fewest coefficients, then lowest order)
// whose score is within one standard error of the best (one-SE rule).
//
// Anisotropy (anisotropy.h): before the scan the data are tested for
// anisotropy (halfdiff-hsh with and without phi_h harmonics, held out). Anisotropic
// data: the isotropic families are not scored and are listed in `rejected`
// with the reason. Isotropic or undetermined data (e.g. every incidence at
// one azimuth): every family competes; none is preferred, the one-SE rule
// favours the smaller (usually isotropic) models.
//
// Stability (what the data can support): f = 0 scores
// zero_score = sqrt(mean_s (|f_s| / d_s)^2) <= 1 on the same samples.
// - supported: the best score plus its standard error is below zero_score.
//   Otherwise no candidate predicts held-out samples (incidences, for
//   grouped folds) significantly better than f = 0, "the data cannot
//   support a high order", and the chosen model is the smallest candidate
//   (fewest coefficients, then best score) that passes the physical checks.
// - physical checks (physical_checks.h) of the one-SE choice, fitted on all
//   samples: it passes (is "stable") when on the dense grid
//   min f >= -max_negative max |f_measured| (no negative lobes), the
//   directional albedo <= max_albedo max(1, A_0), A_0 the albedo of the
//   data's least-squares constant (data whose own level implies more than
//   1, e.g. a retro-reflector's peak-dominated samples, are not blamed on
//   the model; 5 % slack for noise and calibration), and far from every
//   sample |f| <= max_far_ratio max |f_measured| (no blow-up between the
//   measured incidences). If it fails, the
//   smallest passing candidate within one standard error of the best is
//   chosen instead; if none passes the choice stands and the verdict says
//   so (typically brdf-coscos models, negative within a few degrees of the
//   horizon, outside the score domain).
//   (A lower order "not significantly worse than a high one" is the one-SE
//   rule itself.)
//
// Basis variants (issue 17): the half/difference families are scored at
// every theta_h warp exponent gamma of AutoOptions::theta_h_warps (basis.h;
// default {1, 0.5, 0.35}: 1 the unwarped family, 0.5 MERL's own theta_h
// spacing, 0.35 the best measured with the log link on a sharp lobe; below
// ~0.3 a lobe of m >= 0.1 gains nothing and the broad part loses
// resolution, docs/HALFDIFF.md), each warp one more variant of the family
// with its own order scan; other families have gamma = 1 only. Equal size
// and equal score: the larger gamma (the less warped) first.
// Each halfdiff-hsh warp is scored with every degree cap pair (P, Q) of
// AutoOptions::halfdiff_caps too (basis.h: p <= P in theta_d, |q| <= Q in
// phi_d, the order N bounding theta_h alone; default none, (4, 2), (5, 2),
// (6, 4)): within 120 coefficients they reach order 14, 11 and 7 in
// theta_h where the uncapped family stops at 6, which a sharp lobe needs
// (docs/HALFDIFF_AUTO.md). halfdiff-hsh-aniso is scored uncapped only: its
// size grows as (N + 1)^2 in the order, so caps buy it little theta_h
// resolution and would add units of up to ~540 columns at the default size
// cap. Orders at which the caps remove nothing are the
// uncapped variant's and not scored twice; equal size and score: uncapped
// first.
//
// The link: with Link::kLog among AutoOptions::links, the
// log_link_candidates best half/difference identity candidates (by score;
// default 1) are also scored with the log link y = exp(B c) (log_link_fit.h)
// on the same folds, each fold's fit by Levenberg-Marquardt from its own
// log-space start, at lambda 0 (the identity candidates' lambda is in units of y, not
// of log y); they join the candidates and the one-SE rule as any other.
// Only the best is scored by default because each costs K nonlinear fits
// (and a log-linked choice a nonlinear final fit and validation): at 30 000
// samples and 112 coefficients `fit --auto` took 69 CPU seconds with the log
// link against 4.7 without it on a sharp lobe, 12 against 4.1 on the skin
// means (docs/HALFDIFF_AUTO.md). Half/difference candidates only: the link
// is for lobes that a warped theta_h resolves, and scored on any best
// candidate it cost the retro-reflective tape 65 of a 67 s selection (wall,
// isotropic-hsh order 9, no usable score). A log-linked choice is not pruned.
//
// Pruning (coefficient_pruning.h): finally the functions of the chosen
// order that do not pay for themselves are dropped by backward elimination
// scored by the same CV (by default only while the CV error does not rise).
//
// Cost (internal/cv_problem.h): per family, the largest basis within the
// cap is evaluated once per fold and shared by both targets (and so are
// its Grams when the data carry no sigma); order n uses the leading n x n
// blocks of the fold Grams G_k (order-n models are prefixes), fold k
// trains on G - G_k, and the whole lambda grid of one fold and order costs
// one generalised eigendecomposition plus one product with the held-out
// rows; targets that share the Grams share it too (their scans run side by
// side, order by order, each stopping on its own). Screening (screen_ratio
// > 0): every variant is first scored on its orders of at most 100
// functions (its probe: cheap designs and paths); a variant whose probe
// scan already stopped or covers every order keeps those candidates, and
// so does one whose best probe score is worse than screen_ratio (3) times
// the best probe score of all: only the others are scored up to the size
// cap. More functions lower a variant's score by what the probe's orders
// cannot resolve; a variant 3 x worse at <= 100 functions (on the
// Cook-Torrance bench files the isotropic families are 10-11 x worse than
// halfdiff-hsh's, docs/PERFORMANCE.md) would have to gain 3 x more than the
// best one to come within one standard error (~1 % of the score) of it;
// on docs/MODEL_SELECTION.md's cases the choices are the same with and
// without screening, and the largest gain beyond its probe of a variant
// screened there was 2.0 x (helmholtz-hsh on Oren-Nayar sigma 0.5: 5.15 %
// at order 2, 2.53 % at order 4, against the choice's 1.24 %).
// The low orders of a screened variant stay candidates, so the one-SE rule
// and the stability fallback still see its small models. Off by default
// (screen_ratio 0): on 1e4 sharp-lobe samples (tools/plausibility_study.sh)
// uncapped halfdiff-hsh warp 0.5 scored 6.1 x the best probe at <= 100
// functions, and 1.51 % CV at order 11 (504 functions), the best of all;
// screened, the choice was a 136-function capped model at 1.93 % (fresh
// rel_rms 1.08 % against 0.71 %). A variant's gain beyond its probe is not
// bounded by anything the probe measures. Families are scored on `threads` workers at once, with BLAS
// single-threaded inside, and give the same candidates, bit for bit, on
// any number of threads. Pruning judged under the constraints scores the
// whole order and the pruned model on one worker each (each its folds in
// order, warm-started one from the next); the solver of the model kept
// (AutoReport::work) serves the final fit (FitChosen): its sets, and each
// of its validation folds starts from the selection's solution of that fold.
//
// The JSON of the report is in report_json.h.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hsh/family.h"
#include "hshfit/anisotropy.h"
#include "hshfit/coefficient_pruning.h"
#include "hshfit/cross_validation.h"
#include "hshfit/fit.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"
#include "hshfit/physical_checks.h"

namespace hshfit {

namespace internal {
struct OwnedPlausibleSolver;
}

struct AutoOptions {
  std::vector<hsh::Family> families;  // empty: every family in hsh::AllFamilies()
  std::vector<Target> targets = {Target::kBrdf, Target::kBrdfCosCosSoft};
  int max_order = 16;                  // per family, also capped by max_coefficients
  int max_coefficients = 600;          // and by S / 4
  int max_folds = 10;
  std::uint64_t seed = 1;
  bool use_sigma = true;
  double score_max_theta = 85.0 * 3.14159265358979323846 / 180.0;  // radians
  bool test_anisotropy = true;
  AnisotropyOptions anisotropy;
  bool check_stability = true;   // zero-score support test and physical checks
  double max_negative = 0.01;    // of max |f_measured|
  double max_albedo = 1.05;      // times max(1, the data's own albedo level)
  double max_far_ratio = 10.0;   // max |f| far from every sample / max |f_measured|
  bool prune = true;
  PruningOptions pruning;        // use_sigma and score_max_theta are taken from here
  // The chosen model is fitted under the plausibility constraints
  // (FitOptions::plausible), with albedo <= max(1, the data's own albedo
  // level); pruning is then judged by constrained fits.
  bool plausible = true;
  int threads = 0;               // families scored at once (0: WorkerThreads()); same result for any
  // theta_h warp exponents of the half/difference families (header comment);
  // each in (0, 1].
  std::vector<double> theta_h_warps = {1.0, 0.5, 0.35};
  // Degree caps of the half/difference families (header comment); {} = none.
  std::vector<hsh::DegreeCaps> halfdiff_caps = {{}, {4, 2}, {5, 2}, {6, 4}};
  // Links to score; kLog scores the log_link_candidates best identity
  // candidates with the log link too (header comment). The log link is
  // asked for, not the default: its per-fold Levenberg-Marquardt fits cost
  // 168 of a 172 s selection on the retro tape and 15x the selection's CPU
  // on a sharp lobe (docs/HALFDIFF_AUTO.md), against its 3.83 % -> 3.18 %.
  std::vector<Link> links = {Link::kIdentity};
  int log_link_candidates = 1;
  // Screening of the basis variants (header comment, "Cost"): 0 (none) or
  // >= 1, the ratio to the best probe score above which a variant is not
  // scored beyond its probe.
  double screen_ratio = 0.0;  // off (see "Cost" above); 3 was measured

  // Empty if valid, else why not (naming the field).
  std::string Invalid() const;
};

struct Candidate {
  hsh::Family family;
  Target target;
  int order = 0;
  int n_coefficients = 0;
  double lambda = 0;   // best lambda for this candidate
  double score = 0;    // CV rel_rms
  double score_se = 0;
  double theta_h_warp = 1.0;     // gamma of the half/difference families (basis.h)
  hsh::DegreeCaps caps = {};     // their degree caps (basis.h), normalised at `order`
  Link link = Link::kIdentity;
};

struct RejectedFamily {
  hsh::Family family;
  std::string reason;
};

struct Stability {
  bool checked = false;
  bool supported = true;      // best score + se < zero_score
  double zero_score = 1;      // the score of f = 0
  bool physics_checked = false;
  bool physics_pass = true;   // of the chosen model
  PhysicalCheck physics;      // of the chosen model (fitted on all samples, before pruning)
  double data_albedo = 0;     // albedo of the data's least-squares constant (of f cos cos)
  double albedo_limit = 0;    // max_albedo * max(1, data_albedo)
  bool fallback = false;      // the choice is not the one-SE rule's
  std::string verdict;        // one sentence; "" when nothing to say
};

struct AutoReport {
  Candidate chosen;
  Candidate best;                     // lowest score (before the one-SE rule)
  std::vector<Candidate> candidates;  // all, sorted by score
  FoldKind fold_kind = FoldKind::kRandom;
  int n_folds = 0;
  int n_incidences = 0;
  Eigen::Index n_scored = 0;          // samples inside the score domain
  std::string fold_reason;
  std::string rule = "one-standard-error";
  bool anisotropy_tested = false;
  AnisotropyTest anisotropy;
  std::string anisotropy_note;           // why not tested, when not
  std::vector<RejectedFamily> rejected;  // families not scored, with the reason
  // Variants (family, warp, caps) screened out: scored only on their probe's
  // orders (header comment, "Cost"), e.g. "zernike-iso (probe 10.6 x the best)".
  std::vector<std::string> screened;
  Stability stability;
  bool pruned = false;                   // pruning ran (it may keep everything)
  Pruning pruning;                       // pruning.kept: the final model's functions
  std::string pruning_verdict;           // the pruned model's physical checks, when judged
  std::vector<int> fold;                 // fold of each sample
  bool plausible = false;                // the final fit is constrained (AutoOptions::plausible)
  double max_albedo = 1.0;               // its albedo bound
  std::vector<double> theta_h_warps;     // warps the half/difference families were scored at
  int n_log_link_scored = 0;             // log-linked candidates scored
  double log_link_time_s = 0;            // their cost
  double time_s = 0;
  // Work FitChosen reuses (not part of the report's content): the
  // constrained solver of the final model when the selection fitted it under
  // the constraints (its sets and per-fold warm starts); null otherwise.
  std::shared_ptr<internal::OwnedPlausibleSolver> work;

  // One sentence when no candidate predicts held-out data to better than
  // 25 % rel_rms; "" otherwise.
  std::string Warning() const;
  // The summary `hshfit fit --auto` prints before the fit's own.
  std::string FullReport() const;
};

AutoReport SelectModel(const Measurements& data, const AutoOptions& options);

// " warp G" and " link log" where c has them ("" for an unwarped,
// identity-linked candidate): the words the reports add to its name.
std::string VariantText(const Candidate& c);
// One line: the chosen candidate (family, order, variant, target,
// coefficients kept) and its CV score, with the unwarped identity-linked
// score of the same order beside it when the choice is a variant; `hshfit
// fit --auto` stores it as the model attribute auto_choice.
std::string AutoChoiceText(const AutoReport& report);

// The options of a fit of candidate `c`: `base` (solver, sigma, checks, ...)
// with c's family, order, theta_h warp, degree caps, link, target and smoothness lambda; the default qr
// becomes the rank-revealing cod for more than one coefficient.
FitOptions CandidateFitOptions(const Candidate& c, FitOptions base);
// The options of the final fit of a selection: its chosen candidate as
// above, the functions pruning kept, and held-out validation over the
// selection's own folds. `hshfit fit --auto` fits exactly this.
FitOptions ChosenFitOptions(const AutoReport& report, FitOptions base);
// The final fit of a selection: Fit(data, ChosenFitOptions(report, base)),
// reusing the selection's constrained solver (report.work) for the
// plausible fit and its constrained validation folds, which start from the
// selection's solutions of the same folds. The same model as that Fit to
// the constrained solve's tolerances (tests/fitter/select/
// model_selection_test.cpp, FitChosen*). `data` must be the selection's;
// not for concurrent calls with one report.
FitReport FitChosen(const Measurements& data, const AutoReport& report, FitOptions base);

}  // namespace hshfit
