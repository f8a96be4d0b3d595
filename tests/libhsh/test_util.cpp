#include "test_util.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <set>
#include <sstream>
#include <utility>

#include "hsh/halfdiff.h"
#include "hsh/hsh.h"
#include "hsh/legendre.h"
#include "hsh/zernike.h"

namespace hsh::test {

std::vector<Direction> RandomDirections(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Direction> d(count);
  for (int k = 0; k < count; ++k) {
    d[k].theta = std::acos(u(rng));
    d[k].phi = 2 * kPi * u(rng);
  }
  if (count > 0) d[0] = {0.0, 0.3};
  if (count > 1) d[1] = {kPi / 2, 4.0};
  return d;
}

DirectionPairs RandomPairs(int count, unsigned seed) {
  const auto in = RandomDirections(count, seed);
  auto out = RandomDirections(count, seed + 7919);
  // Keep the edge directions paired with interior ones, and add the
  // diagonal u_i == u_o, where reciprocity must hold trivially.
  if (count > 1) std::swap(out[0], out[count - 1]);
  if (count > 2) out[2] = in[2];
  DirectionPairs x(count);
  for (int k = 0; k < count; ++k) x.set(k, in[k], out[k]);
  return x;
}

std::string Str(const Direction& d) {
  std::ostringstream os;
  os << std::setprecision(17) << "(theta=" << d.theta << ", phi=" << d.phi << ")";
  return os.str();
}

std::string Str(const BasisIndex& b) {
  std::ostringstream os;
  os << "(n,m,p,q)=(" << b.n << "," << b.m << "," << b.p << "," << b.q << ")";
  return os.str();
}

std::string Str(const Basis& basis) { return basis.name(); }

std::string StrPair(const DirectionPairs& x, Eigen::Index r) {
  return "pair " + std::to_string(r) + ": u_i=" + Str(x.in(r)) + " u_o=" + Str(x.out(r));
}

MaxDiff MaxAbsDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  MaxDiff d;
  (a - b).cwiseAbs().maxCoeff(&d.row, &d.col);
  d.value = a.size() > 0 ? std::abs(a(d.row, d.col) - b(d.row, d.col)) : 0.0;
  return d;
}

MaxDiff MaxRelDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  MaxDiff d;
  const Eigen::MatrixXd r = (a - b).cwiseAbs().cwiseQuotient(b.cwiseAbs().cwiseMax(1.0));
  if (r.size() == 0) return d;
  d.value = r.maxCoeff(&d.row, &d.col);
  return d;
}

PairQuadrature ExactPairQuadrature(int order) {
  const auto h = ExactHemisphereQuadrature(order);
  return MakePairQuadrature(h, h);
}

PairQuadrature ExactHalfDiffQuadrature(int order, double theta_h_warp) {
  std::vector<double> x, w;
  GaussLegendre(order + 1, 0.0, 1.0, &x, &w);  // cos theta_h
  const auto d = ExactHemisphereQuadrature(order);
  const Eigen::Index nd = static_cast<Eigen::Index>(d.directions.size());
  PairQuadrature q;
  q.pairs.resize(static_cast<Eigen::Index>(x.size()) * nd);
  q.weights.resize(q.pairs.size());
  Eigen::Index r = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    for (Eigen::Index j = 0; j < nd; ++j, ++r) {
      const HalfDiff hd{UnwarpThetaH(std::acos(x[k]), theta_h_warp), std::fmod(0.37 + 1.3 * double(r), 2 * kPi),
                        d.directions[j].theta, d.directions[j].phi};
      Direction in, out;
      FromHalfDiff(hd, &in, &out);  // below the horizon for some nodes: kept
      q.pairs.set(r, in, out);
      q.weights[r] = w[k] * d.weights[j];
    }
  }
  return q;
}

PairQuadrature ExactHalfDiffAnisoQuadrature(int order, double theta_h_warp) {
  const auto h = ExactHemisphereQuadrature(order), d = ExactHemisphereQuadrature(order);
  const Eigen::Index nh = static_cast<Eigen::Index>(h.directions.size());
  const Eigen::Index nd = static_cast<Eigen::Index>(d.directions.size());
  PairQuadrature q;
  q.pairs.resize(nh * nd);
  q.weights.resize(nh * nd);
  Eigen::Index r = 0;
  for (Eigen::Index k = 0; k < nh; ++k) {
    for (Eigen::Index j = 0; j < nd; ++j, ++r) {
      const HalfDiff hd{UnwarpThetaH(h.directions[k].theta, theta_h_warp), h.directions[k].phi, d.directions[j].theta, d.directions[j].phi};
      Direction in, out;
      FromHalfDiff(hd, &in, &out);  // below the horizon for some nodes: kept
      q.pairs.set(r, in, out);
      q.weights[r] = h.weights[k] * d.weights[j];
    }
  }
  return q;
}

PairQuadrature ExactHalfDiffQuadrature(Family family, int order, double theta_h_warp) {
  return family == Family::kHalfDiffHshAniso ? ExactHalfDiffAnisoQuadrature(order, theta_h_warp)
                                             : ExactHalfDiffQuadrature(order, theta_h_warp);
}

Eigen::MatrixXd GramColumns(const std::vector<const Basis*>& bases, const PairQuadrature& q,
                            const std::vector<int>& cols) {
  Eigen::Index total = 0;
  for (const Basis* b : bases) total += b->size();
  const bool full = cols.empty();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(total, full ? total : Eigen::Index(cols.size()));
  constexpr Eigen::Index kBlock = 2048;
  Eigen::MatrixXd a;
  for (Eigen::Index r0 = 0; r0 < q.pairs.size(); r0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, q.pairs.size() - r0);
    a.resize(rows, total);
    Eigen::Index c0 = 0;
    for (const Basis* b : bases) {
      b->Evaluate(q.pairs, r0, rows, a.middleCols(c0, b->size()));
      c0 += b->size();
    }
    a = q.weights.segment(r0, rows).cwiseSqrt().asDiagonal() * a;
    if (full) {
      g.selfadjointView<Eigen::Lower>().rankUpdate(a.transpose());
    } else {
      const Eigen::MatrixXd sampled = a(Eigen::all, cols);  // contiguous for the GEMM kernel
      g.noalias() += a.transpose() * sampled;
    }
  }
  if (full) g.triangularView<Eigen::StrictlyUpper>() = g.transpose();
  return g;
}

MaxDiff GramDeviation(const Eigen::MatrixXd& g, const std::vector<int>& cols) {
  Eigen::MatrixXd id = Eigen::MatrixXd::Zero(g.rows(), g.cols());
  for (Eigen::Index k = 0; k < g.cols(); ++k) id(cols.empty() ? k : cols[k], k) = 1.0;
  return MaxAbsDiff(g, id);
}

std::vector<int> SampleColumns(const std::vector<BasisIndex>& index, int extra, unsigned seed) {
  std::set<int> chosen;
  std::set<std::pair<int, int>> seen_a, seen_b;
  // Pass 1 takes columns whose a and b are both new in their roles (the
  // diagonal B_aa, chains (a, a+1)); pass 2 whatever is still missing.
  for (bool both : {true, false}) {
    for (int j = 0; j < static_cast<int>(index.size()); ++j) {
      const std::pair<int, int> a{index[j].n, index[j].m}, b{index[j].p, index[j].q};
      const bool new_a = !seen_a.count(a), new_b = !seen_b.count(b);
      if (both ? (new_a && new_b) : (new_a || new_b)) {
        chosen.insert(j);
        seen_a.insert(a);
        seen_b.insert(b);
      }
    }
  }
  if (index.empty()) return {};
  chosen.insert(static_cast<int>(index.size()) - 1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(index.size()) - 1);
  for (int k = 0; k < extra; ++k) chosen.insert(pick(rng));
  return {chosen.begin(), chosen.end()};
}

std::vector<SingleFunction> Singles(bool zernike, int order) {
  std::vector<SingleFunction> f;
  for (int n = 0; n <= order; ++n) {
    for (int m = -n; m <= n; ++m) {
      if (!zernike || (n - std::abs(m)) % 2 == 0) f.push_back({n, m});
    }
  }
  return f;
}

Eigen::MatrixXd PolarValues(bool zernike, int order, const std::vector<SingleFunction>& f,
                            const std::vector<Direction>& d) {
  const int count = static_cast<int>(d.size());
  std::vector<double> theta(count);
  for (int s = 0; s < count; ++s) theta[s] = d[s].theta;
  const int slots = zernike ? ZernikeRadialCount(order) : LegendreCount(order);
  std::vector<double> table(static_cast<size_t>(slots) * std::max(count, 1));
  if (zernike) {
    ZernikePolarBatch(order, theta.data(), count, table.data(), count);
  } else {
    HemisphericalLegendreBatch(order, theta.data(), count, table.data(), count);
  }
  Eigen::MatrixXd v(count, f.size());
  for (size_t j = 0; j < f.size(); ++j) {
    const int am = std::abs(f[j].m);
    const int slot = zernike ? ZernikeRadialIndex(f[j].n, am) : LegendreIndex(f[j].n, am);
    for (int s = 0; s < count; ++s) v(s, j) = table[static_cast<size_t>(slot) * count + s];
  }
  return v;
}

Eigen::MatrixXd SingleValues(bool zernike, int order, const std::vector<Direction>& d) {
  const auto f = Singles(zernike, order);
  Eigen::MatrixXd v = PolarValues(zernike, order, f, d);
  for (size_t j = 0; j < f.size(); ++j) {
    const int m = f[j].m, am = std::abs(m);
    const double sign = (!zernike && m < 0 && am % 2) ? -1.0 : 1.0;  // (-1)^m, eq. 5
    for (size_t s = 0; s < d.size(); ++s) {
      const double phi = d[s].phi;
      const double az = m == 0 ? 1.0
                        : m > 0 ? std::sqrt(2.0) * std::cos(am * phi)
                                : sign * std::sqrt(2.0) * std::sin(am * phi);
      v(s, j) *= az;
    }
  }
  return v;
}

MaxDiff PolarGramDeviation(bool zernike, int order, int nodes, std::vector<SingleFunction>* f) {
  f->clear();
  for (const auto& s : Singles(zernike, order))
    if (s.m >= 0) f->push_back(s);
  std::vector<double> mu, w;
  GaussLegendre(nodes, 0.0, 1.0, &mu, &w);
  std::vector<Direction> d(nodes);
  for (int t = 0; t < nodes; ++t) d[t] = {std::acos(mu[t]), 0.0};
  const Eigen::MatrixXd v = PolarValues(zernike, order, *f, d);
  const Eigen::Map<const Eigen::VectorXd> wv(w.data(), nodes);
  MaxDiff worst;
  // Functions of different m are orthogonal through the azimuth only: one
  // Gram per m.
  for (int m = 0; m <= order; ++m) {
    std::vector<int> cols;
    for (int j = 0; j < static_cast<int>(f->size()); ++j)
      if ((*f)[j].m == m) cols.push_back(j);
    const Eigen::MatrixXd vm = v(Eigen::all, cols);
    const Eigen::MatrixXd g = 2 * kPi * vm.transpose() * wv.asDiagonal() * vm;
    const MaxDiff d = GramDeviation(g, {});
    if (!(d.value <= worst.value)) worst = {d.value, cols[d.row], cols[d.col]};
  }
  return worst;
}

void RecordValue(const std::string& key, double value) {
  std::ostringstream os;
  os << std::setprecision(3) << std::scientific << value;
  testing::Test::RecordProperty(key, os.str());
}

bool IsZernike(Family family) {
  return family == Family::kZernikeIso || family == Family::kZernikeAniso;
}

}  // namespace hsh::test
