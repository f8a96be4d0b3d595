#include "halfdiff_basis.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "hsh/hsh.h"
#include "hsh/legendre.h"
#include "single_family.h"

namespace hsh::internal {
namespace {

// Rows are evaluated in chunks that keep the Legendre tables in cache.
constexpr Eigen::Index kChunk = 128;

// Whether (u_o, u_i) comes before (u_i, u_o) in the canonical pair order
// (theta, then phi). Both orders of a pair are evaluated from the canonical
// one, so reciprocity (even q) and anti-reciprocity (odd q) hold bit-exactly
// rather than to the rounding of two different rotations.
bool Swapped(double theta_i, double phi_i, double theta_o, double phi_o) {
  return theta_o < theta_i || (theta_o == theta_i && phi_o < phi_i);
}

// Half/difference angles of pairs [s0, s0 + c) of `x`, each from its
// canonically ordered pair; sign[s] = -1 where the pair was swapped and the
// functions are odd in phi_d (complement), else +1. `ph` may be null.
void CanonicalHalfDiff(const DirectionPairs& x, Eigen::Index s0, int c, bool odd, double* th, double* ph,
                       double* td, double* pd, double* sign) {
  for (int s = 0; s < c; ++s) {
    const Eigen::Index k = s0 + s;
    const Direction in = x.in(k), out_dir = x.out(k);
    const bool swap = Swapped(in.theta, in.phi, out_dir.theta, out_dir.phi);
    const HalfDiff hd = swap ? ToHalfDiff(out_dir, in) : ToHalfDiff(in, out_dir);
    th[s] = hd.theta_h;
    if (ph) ph[s] = hd.phi_h;
    td[s] = hd.theta_d;
    pd[s] = hd.phi_d;
    sign[s] = swap && odd ? -1.0 : 1.0;
  }
}

// theta_h -> u = WarpThetaH(theta_h, gamma) in place (nothing for gamma = 1,
// so the unwarped family is bit for bit what it was).
void WarpInPlace(double gamma, int c, double* th) {
  if (gamma == 1.0) return;
  for (int s = 0; s < c; ++s) th[s] = WarpThetaH(th[s], gamma);
}

// The warp of the reference evaluators, written out from its definition
// (CONVENTIONS 3) rather than through WarpThetaH.
double ReferenceWarp(double theta_h, double gamma) {
  return gamma == 1.0 ? theta_h : std::exp(gamma * std::log(2 * theta_h / kPi)) * kPi / 2;
}

// Whether (p, q) passes the degree caps (basis.h; -1 = none).
bool WithinCaps(const DegreeCaps& caps, int p, int q) {
  return (caps.theta_d < 0 || p <= caps.theta_d) && (caps.phi_d < 0 || (q < 0 ? -q : q) <= caps.phi_d);
}

// Fills prefix[n] (functions of order <= n) from an index sorted by order.
std::vector<int> Prefix(const std::vector<BasisIndex>& index, int order) {
  std::vector<int> prefix(order + 1, 0);
  for (const auto& b : index) prefix[b.order()]++;
  for (int n = 1; n <= order; ++n) prefix[n] += prefix[n - 1];
  return prefix;
}

// D_npq = sqrt(2 pi) T_n^0(theta_h) c_q T_p^q(theta_d) cos(q phi_d);
// q even (reciprocal part) or odd (complement).
class HalfDiffBasis final : public Basis {
 public:
  HalfDiffBasis(int order, Part part, double theta_h_warp, DegreeCaps caps)
      : Basis(Family::kHalfDiffHsh, part, order, theta_h_warp, caps) {
    const int parity = part == Part::kReciprocal ? 0 : 1;
    // Functions of order k = max(n, p), k = 0, 1, ...: the order-N list is a
    // prefix of the order-(N+1) one.
    for (int k = 0; k <= order; ++k) {
      for (int n = 0; n <= k; ++n) {
        for (int p = 0; p <= k; ++p) {
          if (std::max(n, p) != k) continue;
          for (int q = parity; q <= p; q += 2) {
            if (!WithinCaps(caps, p, q)) continue;
            index_.push_back({n, 0, p, q});
            slot_h_.push_back(LegendreIndex(n, 0));
            slot_d_.push_back(LegendreIndex(p, q));
            scale_.push_back(std::sqrt(2 * kPi) * (q == 0 ? 1.0 : std::sqrt(2.0)));
          }
        }
      }
    }
    prefix_ = Prefix(index_, order);
  }

  void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    HSH_CHECK(out.rows() == count && out.cols() == size(), "output block has the wrong shape");
    HSH_CHECK(begin >= 0 && begin + count <= x.size(), "rows out of range");
    thread_local std::vector<double> th, td, pd, sign, lh, ld, cosq;
    const int order = this->order();
    const bool odd = part() == Part::kComplement;
    const size_t rows = static_cast<size_t>(LegendreCount(order));
    for (Eigen::Index r0 = 0; r0 < count; r0 += kChunk) {
      const int c = static_cast<int>(std::min(kChunk, count - r0));
      const Eigen::Index s0 = begin + r0;
      th.resize(c);
      td.resize(c);
      pd.resize(c);
      sign.resize(c);
      CanonicalHalfDiff(x, s0, c, odd, th.data(), nullptr, td.data(), pd.data(), sign.data());
      WarpInPlace(theta_h_warp(), c, th.data());
      lh.resize(rows * c);
      ld.resize(rows * c);
      cosq.resize(static_cast<size_t>(order + 1) * c);
      HemisphericalLegendreBatch(order, th.data(), c, lh.data(), c);
      HemisphericalLegendreBatch(order, td.data(), c, ld.data(), c);
      TrigBatch(order, pd.data(), c, cosq.data(), nullptr, c);
      for (int j = 0; j < size(); ++j) {
        const double* h = lh.data() + static_cast<size_t>(slot_h_[j]) * c;
        const double* d = ld.data() + static_cast<size_t>(slot_d_[j]) * c;
        const double* cs = cosq.data() + static_cast<size_t>(index_[j].q) * c;
        double* dst = out.col(j).data() + r0;
        const double w = scale_[j];
        for (int s = 0; s < c; ++s) dst[s] = w * h[s] * d[s] * cs[s] * sign[s];
      }
    }
  }

  // Independent of the fast path: ToHalfDiff of the pair as given (no
  // canonical order), the warp written out, factorial Legendre formulas,
  // std::cos.
  double EvaluateReference(int j, const Direction& in, const Direction& out) const override {
    const auto& b = index_[j];
    const HalfDiff hd = ToHalfDiff(in, out);
    return scale_[j] * HemisphericalLegendreReference(b.n, 0, ReferenceWarp(hd.theta_h, theta_h_warp())) *
           HemisphericalLegendreReference(b.p, b.q, hd.theta_d) * std::cos(b.q * hd.phi_d);
  }

 private:
  std::vector<int> slot_h_, slot_d_;
  std::vector<double> scale_;
};


// D_{nm,pq} = H_n^m(theta_h, phi_h) H_p^q(theta_d, phi_d), |m| <= n, |q| <= p,
// q even (reciprocal part) or odd (complement), cos and sin terms of both
// azimuths (eq. 5 signs).
class HalfDiffAnisoBasis final : public Basis {
 public:
  HalfDiffAnisoBasis(int order, Part part, double theta_h_warp, DegreeCaps caps)
      : Basis(Family::kHalfDiffHshAniso, part, order, theta_h_warp, caps), single_(SingleFamily::Make(SingleKind::kHsh, order)) {
    const int parity = part == Part::kReciprocal ? 0 : 1;
    // Order k = max(n, p), k = 0, 1, ...; within an order the list does not
    // depend on N, so the order-N list is a prefix of the order-(N+1) one.
    for (int k = 0; k <= order; ++k) {
      for (int n = 0; n <= k; ++n) {
        for (int p = 0; p <= k; ++p) {
          if (std::max(n, p) != k) continue;
          for (int m = -n; m <= n; ++m) {
            for (int q = -p; q <= p; ++q) {
              if ((q < 0 ? -q : q) % 2 != parity || !WithinCaps(caps, p, q)) continue;
              index_.push_back({n, m, p, q});
              slot_h_.push_back(HshIndex(n, m));
              slot_d_.push_back(HshIndex(p, q));
            }
          }
        }
      }
    }
    prefix_ = Prefix(index_, order);
  }

  void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    HSH_CHECK(out.rows() == count && out.cols() == size(), "output block has the wrong shape");
    HSH_CHECK(begin >= 0 && begin + count <= x.size(), "rows out of range");
    thread_local std::vector<double> th, ph, td, pd, sign, vh, vd;
    const bool odd = part() == Part::kComplement;
    const size_t rows = static_cast<size_t>(single_->size());
    for (Eigen::Index r0 = 0; r0 < count; r0 += kChunk) {
      const int c = static_cast<int>(std::min(kChunk, count - r0));
      const Eigen::Index s0 = begin + r0;
      th.resize(c);
      ph.resize(c);
      td.resize(c);
      pd.resize(c);
      sign.resize(c);
      CanonicalHalfDiff(x, s0, c, odd, th.data(), ph.data(), td.data(), pd.data(), sign.data());
      WarpInPlace(theta_h_warp(), c, th.data());
      // All single H_k at h and at d (polar tables once, azimuths by the
      // Chebyshev recurrence), rows k = n^2 + n + m.
      vh.resize(rows * c);
      vd.resize(rows * c);
      single_->Values(th.data(), ph.data(), c, vh.data(), c);
      single_->Values(td.data(), pd.data(), c, vd.data(), c);
      for (int j = 0; j < size(); ++j) {
        const double* h = vh.data() + static_cast<size_t>(slot_h_[j]) * c;
        const double* d = vd.data() + static_cast<size_t>(slot_d_[j]) * c;
        double* dst = out.col(j).data() + r0;
        if (odd) {
          for (int s = 0; s < c; ++s) dst[s] = h[s] * d[s] * sign[s];
        } else {
          for (int s = 0; s < c; ++s) dst[s] = h[s] * d[s];
        }
      }
    }
  }

  // Independent of the fast path: ToHalfDiff of the pair as given (no
  // canonical order), the warp written out, factorial Legendre formulas,
  // std::cos/sin.
  double EvaluateReference(int j, const Direction& in, const Direction& out) const override {
    const auto& b = index_[j];
    const HalfDiff hd = ToHalfDiff(in, out);
    return HshReference(b.n, b.m, Direction{ReferenceWarp(hd.theta_h, theta_h_warp()), hd.phi_h}) *
           HshReference(b.p, b.q, Direction{hd.theta_d, hd.phi_d});
  }

 private:
  std::unique_ptr<SingleFamily> single_;
  std::vector<int> slot_h_, slot_d_;
};
}  // namespace

std::unique_ptr<Basis> MakeHalfDiffBasis(int order, Part part, double theta_h_warp, DegreeCaps caps) {
  return std::make_unique<HalfDiffBasis>(order, part, theta_h_warp, caps);
}

int HalfDiffBasisSize(int order, Part part) {
  long long per_n = 0;
  for (int p = 0; p <= order; ++p) per_n += part == Part::kReciprocal ? p / 2 + 1 : (p + 1) / 2;
  return static_cast<int>((order + 1) * per_n);
}

std::unique_ptr<Basis> MakeHalfDiffAnisoBasis(int order, Part part, double theta_h_warp, DegreeCaps caps) {
  return std::make_unique<HalfDiffAnisoBasis>(order, part, theta_h_warp, caps);
}

int HalfDiffAnisoBasisSize(int order, Part part) {
  const long long n = order, singles = (n + 1) * (n + 1);
  const long long even = (n + 1) * (n + 2) / 2 - (n + 1) / 2;  // sum_p #{q even, |q| <= p}
  return static_cast<int>(singles * (part == Part::kReciprocal ? even : singles - even));
}

}  // namespace hsh::internal
