#include "hsh/basis.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "halfdiff_basis.h"
#include "single_family.h"

namespace hsh {

int Basis::size_at_order(int n) const {
  HSH_CHECK(n >= 0 && n <= order_, "order out of range for this basis");
  return prefix_[n];
}

Eigen::MatrixXd Basis::Evaluate(const DirectionPairs& x) const {
  Eigen::MatrixXd out(x.size(), size());
  Evaluate(x, 0, x.size(), out);
  return out;
}

std::string Basis::name() const {
  std::ostringstream os;
  os << ToString(family_) << (part_ == Part::kComplement ? " complement" : "") << " order "
     << order_ << " (" << size() << " functions)";
  if (theta_h_warp_ != 1.0) os << " warp " << theta_h_warp_;
  if (caps_.theta_d >= 0) os << " theta_d order " << caps_.theta_d;
  if (caps_.phi_d >= 0) os << " phi_d order " << caps_.phi_d;
  return os.str();
}

namespace {

using internal::SingleFamily;
using internal::SingleKind;
using internal::SingleTables;

// Rows are evaluated in chunks that keep the single-function tables in cache.
constexpr Eigen::Index kChunk = 128;

SingleKind KindOf(Family f) {
  return (f == Family::kZernikeIso || f == Family::kZernikeAniso) ? SingleKind::kZernike
                                                                   : SingleKind::kHsh;
}

// Fills prefix_[n] from an index table sorted by order.
std::vector<int> Prefix(const std::vector<BasisIndex>& index, int order) {
  std::vector<int> prefix(order + 1, 0);
  for (const auto& b : index) prefix[b.order()]++;
  for (int n = 1; n <= order; ++n) prefix[n] += prefix[n - 1];
  return prefix;
}

// Anisotropic tensor basis: pairs a <= b (reciprocal) or a < b (complement)
// of single functions, B = (S_a(u_i) S_b(u_o) +- S_b(u_i) S_a(u_o)) * scale.
class AnisotropicBasis final : public Basis {
 public:
  AnisotropicBasis(Family family, int order, Part part)
      : Basis(family, part, order), single_(SingleFamily::Make(KindOf(family), order)) {
    const bool sym = part == Part::kReciprocal;
    // Singles are sorted by n, so iterating b outermost sorts pairs by order.
    for (int b = 0; b < single_->size(); ++b) {
      for (int a = 0; a <= b; ++a) {
        if (!sym && a == b) continue;
        index_.push_back({single_->n(a), single_->m(a), single_->n(b), single_->m(b)});
        a_.push_back(a);
        b_.push_back(b);
        scale_.push_back(sym ? (a == b ? 0.5 : std::sqrt(0.5)) : std::sqrt(0.5));
      }
    }
    prefix_ = Prefix(index_, order);
  }

  void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    HSH_CHECK(out.rows() == count && out.cols() == size(), "output block has the wrong shape");
    HSH_CHECK(begin >= 0 && begin + count <= x.size(), "rows out of range");
    thread_local SingleTables ti, to;
    const double sign = part() == Part::kReciprocal ? 1.0 : -1.0;
    for (Eigen::Index r0 = 0; r0 < count; r0 += kChunk) {
      const int c = static_cast<int>(std::min(kChunk, count - r0));
      const Eigen::Index s0 = begin + r0;
      single_->Tables(x.theta_i.data() + s0, x.phi_i.data() + s0, c, &ti);
      single_->Tables(x.theta_o.data() + s0, x.phi_o.data() + s0, c, &to);
      for (int j = 0; j < size(); ++j) {
        const double* ia = ti.value.data() + static_cast<size_t>(a_[j]) * c;
        const double* ib = ti.value.data() + static_cast<size_t>(b_[j]) * c;
        const double* oa = to.value.data() + static_cast<size_t>(a_[j]) * c;
        const double* ob = to.value.data() + static_cast<size_t>(b_[j]) * c;
        double* dst = out.col(j).data() + r0;
        const double w = scale_[j];
        for (int s = 0; s < c; ++s) dst[s] = w * (ia[s] * ob[s] + sign * ib[s] * oa[s]);
      }
    }
  }

  double EvaluateReference(int j, const Direction& in, const Direction& out) const override {
    const double sign = part() == Part::kReciprocal ? 1.0 : -1.0;
    const int a = a_[j], b = b_[j];
    return scale_[j] * (single_->Reference(a, in) * single_->Reference(b, out) +
                        sign * single_->Reference(b, in) * single_->Reference(a, out));
  }

 private:
  std::unique_ptr<SingleFamily> single_;
  std::vector<int> a_, b_;
  std::vector<double> scale_;
};

// Isotropic basis: c_m (Y_n^m(t_i) Y_p^m(t_o) +- Y_p^m(t_i) Y_n^m(t_o)) cos(m dphi) * scale.
class IsotropicBasis final : public Basis {
 public:
  IsotropicBasis(Family family, int order, Part part)
      : Basis(family, part, order), single_(SingleFamily::Make(KindOf(family), order)) {
    const bool sym = part == Part::kReciprocal;
    for (int p = 0; p <= order; ++p) {
      for (int n = 0; n <= p; ++n) {
        if (!sym && n == p) continue;
        for (int m = 0; m <= n; ++m) {
          if (!single_->Valid(n, m) || !single_->Valid(p, m)) continue;
          index_.push_back({n, m, p, m});
          slot_n_.push_back(single_->polar_slot(n, m));
          slot_p_.push_back(single_->polar_slot(p, m));
          const double cm = m == 0 ? 1.0 : std::sqrt(2.0);
          scale_.push_back(cm * (sym ? (n == p ? 0.5 : std::sqrt(0.5)) : std::sqrt(0.5)));
        }
      }
    }
    prefix_ = Prefix(index_, order);
  }

  void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    HSH_CHECK(out.rows() == count && out.cols() == size(), "output block has the wrong shape");
    HSH_CHECK(begin >= 0 && begin + count <= x.size(), "rows out of range");
    thread_local SingleTables ti, to;
    thread_local std::vector<double> dphi, cosm;
    const double sign = part() == Part::kReciprocal ? 1.0 : -1.0;
    const int order = this->order();
    for (Eigen::Index r0 = 0; r0 < count; r0 += kChunk) {
      const int c = static_cast<int>(std::min(kChunk, count - r0));
      const Eigen::Index s0 = begin + r0;
      single_->PolarTables(x.theta_i.data() + s0, c, &ti);
      single_->PolarTables(x.theta_o.data() + s0, c, &to);
      dphi.resize(c);
      for (int s = 0; s < c; ++s) dphi[s] = x.phi_o[s0 + s] - x.phi_i[s0 + s];
      cosm.resize(static_cast<size_t>(order + 1) * c);
      internal::TrigBatch(order, dphi.data(), c, cosm.data(), nullptr, c);
      for (int j = 0; j < size(); ++j) {
        const double* in_n = ti.polar.data() + static_cast<size_t>(slot_n_[j]) * c;
        const double* in_p = ti.polar.data() + static_cast<size_t>(slot_p_[j]) * c;
        const double* out_n = to.polar.data() + static_cast<size_t>(slot_n_[j]) * c;
        const double* out_p = to.polar.data() + static_cast<size_t>(slot_p_[j]) * c;
        const double* cs = cosm.data() + static_cast<size_t>(index_[j].m) * c;
        double* dst = out.col(j).data() + r0;
        const double w = scale_[j];
        for (int s = 0; s < c; ++s)
          dst[s] = w * (in_n[s] * out_p[s] + sign * in_p[s] * out_n[s]) * cs[s];
      }
    }
  }

  double EvaluateReference(int j, const Direction& in, const Direction& out) const override {
    const double sign = part() == Part::kReciprocal ? 1.0 : -1.0;
    const auto& b = index_[j];
    const double yn_i = single_->PolarReference(b.n, b.m, in.theta);
    const double yp_i = single_->PolarReference(b.p, b.m, in.theta);
    const double yn_o = single_->PolarReference(b.n, b.m, out.theta);
    const double yp_o = single_->PolarReference(b.p, b.m, out.theta);
    return scale_[j] * (yn_i * yp_o + sign * yp_i * yn_o) * std::cos(b.m * (out.phi - in.phi));
  }

 private:
  std::unique_ptr<SingleFamily> single_;
  std::vector<int> slot_n_, slot_p_;
  std::vector<double> scale_;
};

}  // namespace

DegreeCaps NormalizedCaps(int order, DegreeCaps caps) {
  if (caps.theta_d >= order) caps.theta_d = -1;
  const int p_max = caps.theta_d >= 0 ? caps.theta_d : order;  // |q| <= p <= p_max anyway
  if (caps.phi_d >= p_max) caps.phi_d = -1;
  return caps;
}

std::unique_ptr<Basis> MakeBasis(Family family, int order, Part part, double theta_h_warp, DegreeCaps caps) {
  if (order < 0 || order > kMaxOrder) {
    throw PreconditionError("basis order " + std::to_string(order) + " out of range [0, " +
                            std::to_string(kMaxOrder) + "]");
  }
  if (!ValidThetaHWarp(theta_h_warp))
    throw PreconditionError("theta_h warp " + std::to_string(theta_h_warp) + " out of range (0, 1]");
  if (theta_h_warp != 1.0 && !IsHalfDiff(family))
    throw PreconditionError("basis " + ToString(family) + " has no half angle to warp (theta_h warp " +
                            std::to_string(theta_h_warp) + ")");
  if (caps.theta_d < -1 || caps.phi_d < -1)
    throw PreconditionError("degree caps " + std::to_string(caps.theta_d) + ", " + std::to_string(caps.phi_d) +
                            " out of range (-1 = none, else >= 0)");
  if (caps.any() && !IsHalfDiff(family))
    throw PreconditionError("basis " + ToString(family) + " has no theta_d or phi_d to cap");
  caps = NormalizedCaps(order, caps);
  switch (family) {
    case Family::kHelmholtzHsh:
    case Family::kZernikeAniso:
      return std::make_unique<AnisotropicBasis>(family, order, part);
    case Family::kIsotropicHsh:
    case Family::kZernikeIso:
      return std::make_unique<IsotropicBasis>(family, order, part);
    case Family::kHalfDiffHsh:
      return internal::MakeHalfDiffBasis(order, part, theta_h_warp, caps);
    case Family::kHalfDiffHshAniso:
      return internal::MakeHalfDiffAnisoBasis(order, part, theta_h_warp, caps);
  }
  throw PreconditionError("unknown basis family");
}

int BasisSize(Family family, int order, Part part, DegreeCaps caps) {
  if (NormalizedCaps(order, caps).any()) return MakeBasis(family, order, part, 1.0, caps)->size();
  const long long n = order;
  switch (family) {
    case Family::kHelmholtzHsh: {
      const long long k = (n + 1) * (n + 1);
      return static_cast<int>(part == Part::kReciprocal ? k * (k + 1) / 2 : k * (k - 1) / 2);
    }
    case Family::kIsotropicHsh:
      return static_cast<int>(part == Part::kReciprocal ? (n + 1) * (n + 2) * (n + 3) / 6
                                                        : n * (n + 1) * (n + 2) / 6);
    case Family::kHalfDiffHsh:
      return internal::HalfDiffBasisSize(order, part);
    case Family::kHalfDiffHshAniso:
      return internal::HalfDiffAnisoBasisSize(order, part);
    default:
      return MakeBasis(family, order, part)->size();
  }
}

}  // namespace hsh
