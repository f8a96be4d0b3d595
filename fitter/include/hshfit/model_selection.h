// Model selection: the smallest model the data supports (`hshfit fit --auto`).
//
// Candidates are every family (all isotropic families; anisotropic ones too
// unless the data are declared isotropic), both fitted quantities (brdf,
// brdf-coscos) and every order up to a size cap, each with the smoothness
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
// uniform Cook-Torrance data select a constant (every score ~0.34, set by
// grazing samples); with 80 degrees NIST PTFE selects a brdf-coscos model
// that extrapolates badly to its 80-82 degree samples (LOIO 2.1 %); 85
// degrees gives sensible choices on both.
// The chosen model is the smallest (fewest coefficients, then lowest order)
// whose score is within one standard error of the best (one-SE rule).
//
// Folds: grouped by incidence direction when the data have few distinct
// incidences (<= 30, gonioreflectometer-like: random folds would hide
// extrapolation between incidences; with <= 10 groups this is
// leave-one-incidence-out), otherwise random 5-fold.
//
// Cost: per (family, quantity) one design matrix at the largest order and
// per-fold Gram matrices; nested orders use leading blocks (the prefix
// property) and every lambda reuses one generalised eigendecomposition per
// fold and order (RegularisationPath).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hsh/family.h"
#include "hshfit/cross_validation.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

struct AutoOptions {
  std::vector<hsh::Family> families;  // empty: every family in hsh::AllFamilies()
  std::vector<Target> targets = {Target::kBrdf, Target::kBrdfCosCos};
  int max_order = 16;                  // per family, also capped by max_coefficients
  int max_coefficients = 600;          // and by S / 4
  int max_folds = 10;
  std::uint64_t seed = 1;
  bool use_sigma = true;
  double score_max_theta = 85.0 * 3.14159265358979323846 / 180.0;  // radians
};

struct Candidate {
  hsh::Family family;
  Target target;
  int order = 0;
  int n_coefficients = 0;
  double lambda = 0;   // best lambda for this candidate
  double score = 0;    // CV rel_rms
  double score_se = 0;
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
  double time_s = 0;
};

AutoReport SelectModel(const Measurements& data, const AutoOptions& options);

}  // namespace hshfit
