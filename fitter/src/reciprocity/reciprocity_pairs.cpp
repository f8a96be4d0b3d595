// The pair-based reciprocity test: samples whose swapped configuration was
// also measured, found with a k-d tree (reciprocity.h, section 2).
#include <nanoflann.hpp>

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "hsh/error.h"
#include "hshfit/reciprocity.h"

namespace hshfit {
namespace {

using Point = std::array<double, 6>;

// Sample geometries as 6-vectors (u_i, u_o) for the k-d tree.
struct PointCloud {
  std::vector<Point> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

// (u_i, u_o) as Cartesian vectors; isotropic: rotated to phi_i = 0 with
// dphi folded into [0, pi], so that the isotropic swap (t_i, t_o, |dphi|) ->
// (t_o, t_i, |dphi|) is the exchange of the two halves.
Point Embed(hsh::Direction in, hsh::Direction out, bool isotropic) {
  if (isotropic) {
    out.phi = std::abs(std::remainder(out.phi - in.phi, 2 * hsh::kPi));
    in.phi = 0;
  }
  const Eigen::Vector3d a = hsh::ToCartesian(in), b = hsh::ToCartesian(out);
  return {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()};
}

double Distance2(const Point& p, const Point& q, int first) {
  double d2 = 0;
  for (int k = first; k < first + 3; ++k) d2 += (p[k] - q[k]) * (p[k] - q[k]);
  return d2;
}

// Both directions of `q` within the chord `chord` of those of `p`.
bool Within(const Point& p, const Point& q, double chord2) {
  return Distance2(p, q, 0) <= chord2 && Distance2(p, q, 3) <= chord2;
}

}  // namespace

std::vector<SwappedPair> FindSwappedPairs(const hsh::DirectionPairs& x, double tolerance, bool isotropic) {
  if (!(tolerance > 0 && tolerance < hsh::kPi))
    throw hsh::Error("FindSwappedPairs: tolerance must be in (0, pi) radians (ReciprocityOptions::tolerance)");
  ValidateDirections(x, "FindSwappedPairs");
  const Eigen::Index S = x.size();
  std::vector<SwappedPair> pairs;
  if (S < 2) return pairs;
  PointCloud cloud;
  std::vector<Point> swapped;  // the embedding of each sample's swap (u_o, u_i)
  cloud.pts.reserve(static_cast<size_t>(S));
  swapped.reserve(static_cast<size_t>(S));
  for (Eigen::Index s = 0; s < S; ++s) {
    cloud.pts.push_back(Embed(x.in(s), x.out(s), isotropic));
    swapped.push_back(Embed(x.out(s), x.in(s), isotropic));
  }
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>, PointCloud, 6>;
  Tree tree(6, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const double chord = 2 * std::sin(0.5 * tolerance);
  const double chord2 = chord * chord;
  // Each direction within `chord` puts the 6-vector within sqrt(2) chord.
  const double radius2 = 2 * chord2 * (1 + 1e-12);
  // A sample that is its own swap tests repeatability, not reciprocity.
  std::vector<char> self(static_cast<size_t>(S), 0);
  for (Eigen::Index s = 0; s < S; ++s) {
    self[static_cast<size_t>(s)] = Within(cloud.pts[static_cast<size_t>(s)], swapped[static_cast<size_t>(s)], chord2);
  }
  std::set<std::pair<Eigen::Index, Eigen::Index>> found;
  std::vector<std::pair<unsigned int, double>> matches;
  for (Eigen::Index s = 0; s < S; ++s) {
    if (self[static_cast<size_t>(s)]) continue;
    const Point& q = swapped[static_cast<size_t>(s)];
    matches.clear();
    nanoflann::SearchParams params;
    params.sorted = true;
    tree.radiusSearch(q.data(), radius2, matches, params);
    for (const auto& [idx, d2] : matches) {  // nearest first
      const Eigen::Index t = static_cast<Eigen::Index>(idx);
      if (t == s || self[idx] || !Within(q, cloud.pts[idx], chord2)) continue;
      found.insert({std::min(s, t), std::max(s, t)});
      break;
    }
  }
  pairs.reserve(found.size());
  for (const auto& [a, b] : found) pairs.push_back({a, b});
  return pairs;
}

double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double h = p * double(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - double(lo)) * (v[hi] - v[lo]);
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// |v_k| (pair_rel_diff) of every pair with a defined relative difference.
void AppendDifferences(const std::vector<SwappedPair>& pairs, const Eigen::VectorXd& y, std::vector<double>* d) {
  for (const auto& pr : pairs) {
    const double a = y[pr.a], b = y[pr.b];
    const double mean = 0.5 * (std::abs(a) + std::abs(b));
    if (mean > 0) d->push_back(std::abs(a - b) / mean);
  }
}

// Section 2's orientation: is sample s the "lo" member (theta_i < theta_o,
// ties broken by phi_i < phi_o)?
bool IsLo(const hsh::DirectionPairs& x, Eigen::Index s) {
  if (x.theta_i[s] != x.theta_o[s]) return x.theta_i[s] < x.theta_o[s];
  return x.phi_i[s] < x.phi_o[s];
}

// The oriented differences v_k of section 2.
std::vector<double> OrientedDifferences(const std::vector<SwappedPair>& pairs, const hsh::DirectionPairs& x,
                                        const Eigen::VectorXd& y, const Eigen::VectorXd& sigma) {
  std::vector<double> v;
  v.reserve(pairs.size());
  for (const auto& pr : pairs) {
    const Eigen::Index lo = IsLo(x, pr.a) ? pr.a : pr.b, hi = lo == pr.a ? pr.b : pr.a;
    const double diff = y[lo] - y[hi];
    if (sigma.size()) {
      const double s = std::hypot(sigma[lo], sigma[hi]);
      if (s > 0) v.push_back(diff / s);
    } else {
      const double mean = 0.5 * (std::abs(y[lo]) + std::abs(y[hi]));
      if (mean > 0) v.push_back(diff / mean);
    }
  }
  return v;
}

// One-sample two-sided t test of mean(v) = 0.
void TTest(const std::vector<double>& v, PairTest* t) {
  t->mean_oriented = t->t_statistic = t->p_value = kNaN;
  const size_t n = v.size();
  if (static_cast<Eigen::Index>(n) < kMinSignificancePairs) return;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= double(n);
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double se = std::sqrt(ss / double(n - 1) / double(n));
  t->mean_oriented = mean;
  if (!(se > 0)) {  // every difference equal: exact
    t->t_statistic = mean == 0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), mean);
    t->p_value = mean == 0 ? 1.0 : 0.0;
    return;
  }
  t->t_statistic = mean / se;
  const boost::math::students_t dist(double(n - 1));
  t->p_value = std::min(1.0, 2 * boost::math::cdf(boost::math::complement(dist, std::abs(t->t_statistic))));
}

PairTest Summarise(const std::vector<double>& d) {
  PairTest t;
  t.n_pairs = static_cast<Eigen::Index>(d.size());
  t.median = Quantile(d, 0.5);
  t.p95 = Quantile(d, 0.95);
  return t;
}

}  // namespace

PairTest SummarisePairs(const std::vector<SwappedPair>& pairs, const hsh::DirectionPairs& x,
                        const Eigen::VectorXd& values, const Eigen::VectorXd& sigma) {
  HSH_CHECK(values.size() == x.size() && (sigma.size() == 0 || sigma.size() == x.size()),
            "one value (and sigma) per sample");
  std::vector<double> d;
  AppendDifferences(pairs, values, &d);
  PairTest t = Summarise(d);
  t.weighted = sigma.size() > 0;
  TTest(OrientedDifferences(pairs, x, values, sigma), &t);
  return t;
}

PairTest SummarisePairs(const std::vector<SwappedPair>& pairs, const hsh::DirectionPairs& x,
                        const Eigen::MatrixXd& values, const Eigen::MatrixXd& sigma) {
  HSH_CHECK(sigma.size() == 0 || sigma.cols() == 1 || sigma.cols() == values.cols(),
            "sigma must be empty, S x 1 or S x C");
  std::vector<double> d;
  for (Eigen::Index c = 0; c < values.cols(); ++c) AppendDifferences(pairs, values.col(c), &d);
  PairTest t = Summarise(d);
  if (t.n_pairs > 0) t.n_pairs = static_cast<Eigen::Index>(pairs.size());  // geometric pairs
  t.weighted = sigma.size() > 0;
  t.mean_oriented = t.t_statistic = t.p_value = kNaN;
  double p_min = 2.0;
  for (Eigen::Index c = 0; c < values.cols(); ++c) {
    const Eigen::VectorXd s = sigma.size() ? Eigen::VectorXd(sigma.col(std::min(c, sigma.cols() - 1)))
                                           : Eigen::VectorXd();
    const PairTest one = SummarisePairs(pairs, x, Eigen::VectorXd(values.col(c)), s);
    if (std::isnan(one.p_value) || !(one.p_value < p_min)) continue;
    p_min = one.p_value;
    t.mean_oriented = one.mean_oriented;
    t.t_statistic = one.t_statistic;
  }
  if (p_min <= 1.0) t.p_value = std::min(1.0, double(values.cols()) * p_min);
  return t;
}

}  // namespace hshfit
