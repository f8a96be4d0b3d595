#include "halfdiff_basis.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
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

// D_npq = sqrt(2 pi) T_n^0(theta_h) c_q T_p^q(theta_d) cos(q phi_d);
// q even (reciprocal part) or odd (complement).
class HalfDiffBasis final : public Basis {
 public:
  HalfDiffBasis(int order, Part part) : Basis(Family::kHalfDiffHsh, part, order) {
    const int parity = part == Part::kReciprocal ? 0 : 1;
    // Functions of order k = max(n, p), k = 0, 1, ...: the order-N list is a
    // prefix of the order-(N+1) one.
    for (int k = 0; k <= order; ++k) {
      for (int n = 0; n <= k; ++n) {
        for (int p = 0; p <= k; ++p) {
          if (std::max(n, p) != k) continue;
          for (int q = parity; q <= p; q += 2) {
            index_.push_back({n, 0, p, q});
            slot_h_.push_back(LegendreIndex(n, 0));
            slot_d_.push_back(LegendreIndex(p, q));
            scale_.push_back(std::sqrt(2 * kPi) * (q == 0 ? 1.0 : std::sqrt(2.0)));
          }
        }
      }
    }
    prefix_.assign(order + 1, 0);
    for (const auto& b : index_) prefix_[b.order()]++;
    for (int n = 1; n <= order; ++n) prefix_[n] += prefix_[n - 1];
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
      for (int s = 0; s < c; ++s) {
        const Eigen::Index k = s0 + s;
        const Direction in = x.in(k), out_dir = x.out(k);
        const bool swap = Swapped(in.theta, in.phi, out_dir.theta, out_dir.phi);
        const HalfDiff hd = swap ? ToHalfDiff(out_dir, in) : ToHalfDiff(in, out_dir);
        th[s] = hd.theta_h;
        td[s] = hd.theta_d;
        pd[s] = hd.phi_d;
        sign[s] = swap && odd ? -1.0 : 1.0;
      }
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
  // canonical order), factorial Legendre formulas, std::cos.
  double EvaluateReference(int j, const Direction& in, const Direction& out) const override {
    const auto& b = index_[j];
    const HalfDiff hd = ToHalfDiff(in, out);
    return scale_[j] * HemisphericalLegendreReference(b.n, 0, hd.theta_h) *
           HemisphericalLegendreReference(b.p, b.q, hd.theta_d) * std::cos(b.q * hd.phi_d);
  }

 private:
  std::vector<int> slot_h_, slot_d_;
  std::vector<double> scale_;
};

}  // namespace

std::unique_ptr<Basis> MakeHalfDiffBasis(int order, Part part) {
  return std::make_unique<HalfDiffBasis>(order, part);
}

int HalfDiffBasisSize(int order, Part part) {
  long long per_n = 0;
  for (int p = 0; p <= order; ++p) per_n += part == Part::kReciprocal ? p / 2 + 1 : (p + 1) / 2;
  return static_cast<int>((order + 1) * per_n);
}

}  // namespace hsh::internal
