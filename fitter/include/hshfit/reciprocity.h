// Measuring how far a data set violates Helmholtz reciprocity, whether that
// is beyond its noise, and where (CONVENTIONS.md sections 3, 5 and 7; the
// engine of `hshfit reciprocity`).
//
// Notation: S samples (u_i[s], u_o[s]); f the BRDF values (sr^-1; files of
// quantity brdf_cos are divided by cos theta_o first, their sigmas too); y
// the tested quantity (ReciprocityOptions::target):
//   target brdf-coscos (the default): y = f cos t_i cos t_o,
//   target brdf:                      y = f.
// The factor cos t_i cos t_o is symmetric in (u_i, u_o), so y is reciprocal
// exactly when f is, and its antireciprocal part is f_anti cos t_i cos t_o:
// the test is the same, only the norm is cosine-weighted. That weighting is
// why it is the default: microfacet BRDFs (and real materials near grazing)
// grow without bound as theta_i = theta_o -> 90 degrees, where no low-order
// basis follows them, and an unweighted BRDF norm is dominated by those few
// samples (for Cook-Torrance at order 6 the reciprocal fit leaves 68 % of the
// norm, and the complement then fits misfit, not violation); f cos cos is
// bounded and fitted to a few percent (docs/RECIPROCITY.md).
// Sigmas are transformed like y; per-sample weights w_s = 1 / sigma_s^2 when
// sigmas are given (and used), else 1. ||v||_w^2 = sum_s w_s v_s^2; ||v|| is
// the plain (unweighted) Euclidean norm over the samples.
//
// 1. Model-based test. B = the reciprocal basis of the family and order
//    (P_B functions), A = its non-reciprocal complement (same family and
//    order, P_A functions; B and A together span the full tensor-product
//    space, so any function of (u_i, u_o) of that order is B b + A a with
//    B b the reciprocal and A a the antireciprocal part). Two weighted least-
//    squares fits per channel, solved by complete orthogonal decomposition
//    with a relative rank threshold (ReciprocityOptions::rank_tolerance):
//      reciprocal only:     min_b   ||y - B b||_w^2            -> RSS_B,  rank r_B
//      with the complement: min_ba  ||y - B b - A a||_w^2      -> RSS_BA, rank r_BA
//    - violation_l2 = ||d|| / ||y||, d = (B b + A a) - B b_B, the fit with
//      the complement minus the reciprocal-only fit at the samples (norms
//      unweighted; ||d||_w^2 = RSS_B - RSS_BA). d is the part of the data
//      that the complement explains and no reciprocal function of the order
//      can. It estimates ||y_anti|| / ||y||, y_anti(a, b) = (y(a, b) -
//      y(b, a)) / 2 (for target brdf the definition of corruption.h,
//      AddNonReciprocity; for brdf-coscos its cosine-weighted form), when the
//      complement represents y_anti. It is unique and stable even when
//      [B A] is rank deficient or ill-conditioned on the samples (d is a
//      difference of projections, not of coefficients). On a design
//      symmetric under the swap (weights too) B and A are orthogonal in the
//      sample inner product and d = A a exactly; otherwise the reciprocal fit
//      absorbs the part of the violation it can mimic on the samples and
//      ||d|| <= ||A a||.
//    - violation_l2_complement = ||A a|| / ||y||: the complement part of the
//      full fit itself. Equal to violation_l2 on swap-symmetric designs and
//      close to it on well-spread ones; meaningless when [B A] is nearly rank
//      deficient (few incidences), where the minimum-norm split can put large
//      cancelling parts into B b and A a (PTFE at order 6: 10^4 %).
//    - F test of the complement block (the nested-model F test):
//        F = ((RSS_B - RSS_BA) / df1) / (RSS_BA / df2),
//        df1 = r_BA - r_B (the complement's effective size), df2 = S - r_BA,
//      p_value = P(F(df1, df2) > F) (Boost.Math fisher_f). Under "the data
//      are reciprocal, the reciprocal model fits them up to independent
//      Gaussian noise of known relative weights" the p-value is uniform.
//      Model misfit (a reciprocal BRDF the order cannot represent) is not
//      noise: its residual is correlated with the complement on any design
//      that is not swap-symmetric, so large data sets of sharp BRDFs give
//      small p-values even when exactly reciprocal. Judge the p-value together
//      with the fit residual (nrmse_full, and reduced_chi2 when sigmas are
//      known) and violation_l2; see docs/RECIPROCITY.md.
//    - Rank deficiency is handled through the ranks: when the samples do not
//      determine the whole complement (e.g. fewer distinct incidence angles
//      than the order needs), df1 < P_A, the complement's coefficients are the
//      minimum-norm choice (so violation_l2_complement is one admissible
//      split among many, while violation_l2 is unaffected), and a warning
//      says so. df1 = 0
//      (the complement is not identifiable at all) gives f_statistic and
//      p_value NaN.
//    Overall (all channels): violation_l2 = sqrt(sum_c ||d_c||^2 /
//    sum_c ||y_c||^2); p_value = min(1, C min_c p_c) (Bonferroni: valid for
//    channels of any dependence, as wavelengths of one instrument are);
//    f_statistic = that of the channel with the smallest p-value.
//
// 2. Pair-based test (model free). Sample b is the swap of sample a when
//    u_i[b] is within `tolerance` (angle) of u_o[a] and u_o[b] within it of
//    u_i[a]. For isotropic families the comparison is made in (theta_i,
//    theta_o, |dphi|) (directions rotated to phi_i = 0 with dphi folded into
//    [0, pi]). Found with a k-d tree (nanoflann) over the 6-vectors
//    (u_i, u_o): each sample is matched to its nearest swapped neighbour,
//    every unordered pair counted once. Samples that are their own swap
//    within the tolerance (isotropic: theta_i = theta_o, whatever dphi, by
//    the bilateral symmetry; anisotropic: u_i = u_o) are excluded, and so are pairs involving them:
//    they test repeatability, not reciprocity. pair_rel_diff =
//    |y_a - y_b| / ((|y_a| + |y_b|) / 2) (pairs with y_a = y_b = 0 skipped);
//    the report gives n_pairs, its median and 95th percentile (linear
//    interpolation between order statistics), NaN when there are no pairs.
//    Significance (model free): each pair is oriented, lo = the member with
//    theta_i < theta_o (ties: phi_i < phi_o), hi = the other, and
//      v_k = (y_lo - y_hi) / ((|y_lo| + |y_hi|) / 2)         without sigmas,
//      v_k = (y_lo - y_hi) / sqrt(sigma_lo^2 + sigma_hi^2)   with sigmas;
//    t = mean(v) / (sd(v) / sqrt(n)), p_value = 2 P(T_{n-1} > |t|) (Student t,
//    Boost.Math; NaN below kMinSignificancePairs pairs). The spread is always
//    estimated from the pairs themselves (sigmas only weigh them), so the
//    mismatch of pairs matched within the tolerance and misestimated sigmas
//    widen the spread instead of faking significance. Reciprocal data give
//    mean(v) = 0 up to noise; the classic mistakes do not: f cos t_o stored
//    as f gives y_lo - y_hi = f (cos t_o - cos t_i) < 0 in every pair, and a
//    violation that keeps its sign on one side of theta_i = theta_o is seen
//    likewise. What it cannot see is a violation whose sign changes across
//    the pairs (it averages out of the mean): the median and 95th percentile
//    of |v| still show its size. Several channels: per channel, overall
//    p_value = min(1, C min_c p_c) (Bonferroni, as for the model test).
//
// 3. Where. violation_l2 per bin, ||d||_bin / ||y||_bin: per incidence group (the measured incidence
//    polar angles when there are at most kMaxIncidenceGroups distinct ones,
//    grouped within 0.5 degree; else 10-degree theta_i bins) and per 10-degree
//    theta_o bin.
//
// 4. Diagnosis of the classic mistakes: the full fit (with complement) is
//    repeated on transformed data restricted to theta_i, theta_o <=
//    diagnosis_max_theta (so 1 / cos stays bounded), and violation_l2 of each
//    variant is compared with the untransformed data on the same samples.
//    - Cosine factors: y / cos t_o, y cos t_o, y / cos t_i, y cos t_i (sigmas
//      transformed alike). Reciprocity fixes the quantity only up to a
//      reciprocal factor g(t_i) g(t_o), so these fall into two classes that
//      reciprocity cannot split further: values of the form f cos t_o (a
//      cosine-weighted BRDF stored as a BRDF; fixed by / cos t_o, or by
//      cos t_i, which gives the reciprocal f cos t_i cos t_o) and of the form
//      f cos t_i (fixed by / cos t_i or by cos t_o). The verdict names the
//      likelier fix of the better class.
//    - Labelling conventions (anisotropic families only). Exchanging the
//      u_i and u_o labels is invisible: reciprocity is exactly the statement
//      that it changes nothing. What is testable is a convention error on one
//      of the two directions: its azimuth measured from the opposite side
//      (phi_o -> phi_o + pi, e.g. the propagation direction of the light
//      instead of the direction towards it) or with the opposite handedness
//      (phi_o -> -phi_o). Applying it to u_o or to u_i is the same up to a
//      common rotation or mirror of the frame, which reciprocity does not
//      see, so the u_o forms are tested. Both are invisible for isotropic
//      families (with a single incidence azimuth they only shift or mirror
//      dphi) and for BRDFs invariant under the joint rotation by pi (e.g.
//      anisotropic Beckmann), so a negative answer does not prove the
//      convention right.
//    Each variant is judged twice: by violation_l2 of the model fit (above)
//    and by the swapped pairs among the restricted samples (section 2 on the
//    transformed values; labelling variants re-match the pairs with the
//    transformed directions). Both members of a pair get their own factor, so
//    / cos t_o and * cos t_i change a pair's ratio alike (to the tolerance):
//    the pairs, like the model, see the two classes, not the four factors.
//    Which evidence decides (Diagnosis::evidence):
//    - the model test is valid (section 5): the model. A variant "fixes" the
//      data when the untransformed data are significantly non-reciprocal
//      (p_value < alpha) and its violation_l2 is below kMarkedImprovement
//      times the untransformed one.
//    - the model test is not valid and there are pairs: the pairs. A variant
//      "fixes" the data when the untransformed pairs are significantly
//      non-reciprocal (pair p_value < alpha, at least kMinDiagnosisPairs
//      pairs) and it brings the median pair_rel_diff below
//      kPairMarkedImprovement times the untransformed one ("clearly
//      better"). best is then the variant whose pairs agree best.
//    - neither: no verdict on mix-ups (mixup_found false, evidence "none").
//
// 5. Validity of the model-based test (ModelTestValidity). The F test and
//    violation_l2 measure what the complement explains beyond the reciprocal
//    fit; that means "violation" only when the fit with the complement leaves
//    no more than noise. Model misfit is not noise: on a design that is not
//    swap-symmetric part of it leaks into the complement (on the 3M retro
//    tape, 10-14 % of the residual: violation_l2 7-11 % at fit nrmse 70-85 %)
//    and the p-value then measures misfit. The test is judged per channel;
//    a channel cannot be judged when both
//    (a) the fit with the complement does not fit: with sigmas, reduced_chi2
//        > kMisfitChi2; without sigmas, nrmse_full > kMaxValidNrmse, and
//    (b) the complement removes less than what remains: RSS_B - RSS_BA <
//        RSS_BA (unweighted: violation_l2 < nrmse_full),
//    or when df1 = 0 (no complement function is determined). (b) keeps the
//    test for violations at least as large as the residual, which a leak of
//    a fraction of the residual cannot fake. The test
//    is valid when every channel is; `significant` is then p_value < alpha,
//    otherwise undefined (JSON null), and the report's verdict comes from the
//    pairs (section 6).
//
// 6. Verdict (ReciprocityReport::verdict, verdict_from): the model test when
//    it is valid; else the pair test when there are at least
//    kMinSignificancePairs pairs; else none ("cannot judge").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hsh/basis.h"
#include "hsh/direction.h"
#include "hsh/family.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

// At most this many distinct incidence polar angles are reported one by one.
constexpr int kMaxIncidenceGroups = 16;
// A diagnosis variant must bring violation_l2 below this fraction of the
// untransformed data's to count as a fix ("markedly more reciprocal"). A
// factor 5: a true cosine mix-up of Cook-Torrance drops by a factor 100
// (17 % -> 0.15 %), while a genuine violation of the injected form
// f (cos t_i - cos t_o), which is the antisymmetric part of f cos t_i and so
// looks like a partial mix-up, drops by a factor 3 at most (14 % -> 5 %).
constexpr double kMarkedImprovement = 0.2;
// The pair-based form of that rule (section 4): a variant makes the pairs
// agree "clearly better" when their median pair_rel_diff falls below this
// fraction of the untransformed one's. A factor 2, not 5: the pairs have a
// floor that no transform removes (noise and the mismatch of pairs matched
// within the tolerance: a median of 2 % on the 3M tape), so a mix-up of
// tens of per cent can fall by a factor 5 only on clean data. A transform
// cannot halve it by chance: on reciprocal pairs every cosine factor adds
// |cos t_i - cos t_o| / mean to each pair's difference (0.1-0.6 between the
// tape's 15, 30 and 60 degree incidences), so the untransformed pairs are
// the best of the variants up to noise.
constexpr double kPairMarkedImprovement = 0.5;
// The pair diagnosis needs at least this many pairs: fewer make the median's
// factor 2 a matter of a handful of samples.
constexpr Eigen::Index kMinDiagnosisPairs = 10;
// The pair significance test (section 2) needs at least this many pairs
// (the t statistic needs a spread; with 3 pairs it has 2 degrees of freedom).
constexpr Eigen::Index kMinSignificancePairs = 3;
// Validity of the model test (section 5), with sigmas: a reduced chi-square
// above 2 is not noise. Under the model RSS_BA / df2 has mean 1 and standard
// deviation sqrt(2 / df2) (0.2 at df2 = 50, less with more samples), so 2
// is at least 5 standard deviations out; it also
// means the sigmas understate the scatter by a factor sqrt(2) at least.
constexpr double kMisfitChi2 = 2.0;
// Validity without sigmas: the fit with the complement leaves more than 10 %
// of the data's norm. The leak of misfit into the complement measured on the
// 3M tape is 10-14 % of the residual, so a 10 % residual can fake a
// violation_l2 of 1-1.4 % on its own: the size the test is meant to resolve
// (docs/RECIPROCITY.md: 0.2 % is reciprocal, 5 % a material problem).
// Without sigmas noise and misfit cannot be told apart, so noisy data (more
// than 10 % noise) are refused too; the reason says to give sigmas.
constexpr double kMaxValidNrmse = 0.10;

struct ReciprocityOptions {
  hsh::Family family = hsh::Family::kIsotropicHsh;
  int order = 6;
  // Half/difference families: theta_h enters the basis and its complement
  // warped (hsh/basis.h); 1 is unwarped. Even and odd q stay apart, so the
  // test is unchanged in kind.
  double theta_h_warp = 1.0;
  Target target = Target::kBrdfCosCos;    // the tested quantity y (header comment)
  bool use_sigma = true;                   // weight by /samples/sigma when present
  double tolerance = hsh::kPi / 180;       // pair matching angle, radians (> 0)
  double rank_tolerance = 1e-9;            // COD threshold, relative to the largest pivot
  double alpha = 0.05;                     // significance level for the verdicts
  bool diagnose = true;
  double diagnosis_max_theta = 85 * hsh::kPi / 180;  // in (0, pi/2)

  // Empty if valid, else why not.
  std::string Invalid() const;
};

// The model-based test of one channel (section 1 of the header comment).
struct ModelTestChannel {
  std::string channel;
  double violation_l2 = 0;             // ||d|| / ||y||
  double violation_l2_complement = 0;  // ||A a|| / ||y||
  double f_statistic = 0;          // NaN when df1 = 0
  double p_value = 1;              // NaN when df1 = 0
  double rss_reciprocal = 0, rss_full = 0;  // weighted
  double nrmse_reciprocal = 0, nrmse_full = 0;  // unweighted ||y - fit|| / ||y||
  double reduced_chi2 = 0;         // RSS_BA / df2 (weighted fits only, else NaN)
};


struct ModelTest {
  hsh::Family family = hsh::Family::kIsotropicHsh;
  int order = 0;
  int n_reciprocal = 0, n_complement = 0;  // P_B, P_A
  int rank_reciprocal = 0, rank_full = 0;  // r_B, r_BA (the larger over channels)
  Eigen::Index df1 = 0, df2 = 0;
  bool weighted = false;
  std::vector<ModelTestChannel> channels;
  Eigen::MatrixXd excess;  // S x C: d, the non-reciprocal excess at the samples
  // Overall (header comment): pooled violation, Bonferroni p-value.
  double violation_l2 = 0, f_statistic = 0, p_value = 1;
};

// Fits B and [B A] to `values` (S x C, the tested quantity y) at `x`; `sigma` empty, S x 1 or
// S x C (used as weights 1/sigma^2 when not empty). Throws hsh::Error when
// S <= P_B + P_A (too few samples for the order) or the family has no
// complement.
ModelTest TestReciprocalModel(const hsh::DirectionPairs& x, const Eigen::MatrixXd& values,
                              const Eigen::MatrixXd& sigma, const std::vector<std::string>& channels,
                              hsh::Family family, int order, double rank_tolerance = 1e-9,
                              double theta_h_warp = 1.0);

// Whether the model-based test can judge the data (section 5).
struct ModelTestValidity {
  bool valid = true;
  std::string reason;  // one sentence with the numbers, valid or not
  std::vector<bool> channel_valid;
};
// The rule of section 5 applied to `t`.
ModelTestValidity JudgeModelTest(const ModelTest& t);

// One unordered pair of mutually swapped samples, a < b.
struct SwappedPair {
  Eigen::Index a = 0, b = 0;
};

// The swapped pairs of `x` (section 2 of the header comment); tolerance in
// radians (> 0).
std::vector<SwappedPair> FindSwappedPairs(const hsh::DirectionPairs& x, double tolerance, bool isotropic);

struct PairTest {
  Eigen::Index n_pairs = 0;       // pairs with a defined pair_rel_diff
  double median = 0, p95 = 0;     // of pair_rel_diff; NaN when n_pairs = 0
  // Significance (section 2): mean oriented difference mean(v) (relative
  // without sigmas, in sigmas with them), its t statistic and two-sided
  // p-value; NaN below kMinSignificancePairs pairs (all v equal: t infinite,
  // p-value 0, or 0 and 1 when they are all 0).
  bool weighted = false;
  double mean_oriented = 0, t_statistic = 0, p_value = 1;
};
// pair_rel_diff statistics and significance of `values` (one channel) at
// `x` over `pairs`; `sigma` empty or one per sample.
PairTest SummarisePairs(const std::vector<SwappedPair>& pairs, const hsh::DirectionPairs& x,
                        const Eigen::VectorXd& values, const Eigen::VectorXd& sigma = {});
// The same over all columns of `values` (`sigma` empty, S x 1 or S x C): the
// median and p95 pooled over every pair and channel, the significance per
// channel combined by Bonferroni (mean_oriented and t_statistic those of the
// channel with the smallest p-value); n_pairs counts the geometric pairs.
PairTest SummarisePairs(const std::vector<SwappedPair>& pairs, const hsh::DirectionPairs& x,
                        const Eigen::MatrixXd& values, const Eigen::MatrixXd& sigma = {});

// The p-th quantile (p in [0, 1]) with linear interpolation between order
// statistics (type 7); NaN for an empty vector.
double Quantile(std::vector<double> v, double p);

// One row of a "where" table (in the tested quantity y): samples with lo <= theta < hi (radians); for
// measured incidence groups lo = hi = the group's mean angle.
struct ViolationBin {
  double lo = 0, hi = 0;
  Eigen::Index n = 0;
  double violation_l2 = 0;               // pooled over channels
  std::vector<double> channel_violation;  // per channel
};

// One diagnosis variant (section 4 of the header comment).
struct DiagnosisVariant {
  std::string name;         // "as-is", "divide-cos-theta-o", "phi-o-plus-pi", ...
  std::string description;  // what the transform means
  double violation_l2 = 0;  // pooled over channels, on the restricted samples
  PairTest pairs;           // of the transformed values, on the restricted samples
};

struct Diagnosis {
  bool run = false;
  Eigen::Index n_samples = 0;             // samples within diagnosis_max_theta
  std::vector<DiagnosisVariant> variants;  // variants[0] is "as-is"
  std::string evidence;    // "model", "pairs" or "none": what decided (section 4)
  std::string model_best;  // the variant with the smallest violation_l2
  std::string pair_best;   // the variant with the smallest median pair_rel_diff ("" without pairs)
  std::string best;        // that of the deciding evidence (model_best for "none")
  std::string verdict;     // one sentence, e.g. "values look cosine-weighted ..."
  bool mixup_found = false;
  std::vector<std::string> notes;  // why a check did not run, caveats
};

// The diagnosis of section 4 for BRDF values `values` (S x C) with `sigma`
// (of the BRDF values: empty, S x 1 or S x C) at `x`, tested as
// options.target; `p_value` is the model test's overall
// p-value of the untransformed data (the model verdict needs it below alpha),
// `model_test_valid` its validity (section 5: else the pairs decide).
Diagnosis DiagnoseMixups(const hsh::DirectionPairs& x, const Eigen::MatrixXd& values, const Eigen::MatrixXd& sigma,
                         const ReciprocityOptions& options, double p_value, bool model_test_valid = true);

struct ChannelReciprocity {
  std::string name;
  PairTest pairs;
};

struct ReciprocityReport {
  Eigen::Index n_samples = 0;
  ModelTest model;
  ModelTestValidity validity;
  std::vector<SwappedPair> swapped_pairs;
  std::vector<ChannelReciprocity> channels;  // pair statistics per channel
  PairTest pairs;                            // pooled over channels
  std::vector<ViolationBin> by_incidence, by_outgoing;
  bool incidence_groups = false;  // by_incidence rows are measured incidences
  Diagnosis diagnosis;
  // Section 6: which test decides ("model", "pairs", "none"), its answer
  // (significantly non-reciprocal at alpha; false when verdict_from is
  // "none") and one sentence.
  std::string verdict_from;
  bool non_reciprocal = false;
  std::string verdict;
  std::vector<std::string> warnings;
};

// The whole report. Throws hsh::Error on invalid options or input (too few
// samples for the order).
ReciprocityReport MeasureReciprocity(const Measurements& data, const ReciprocityOptions& options = {});

}  // namespace hshfit
