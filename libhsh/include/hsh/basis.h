// One abstraction for every reciprocal basis on Omega x Omega, so the fitter,
// reports and benchmarks treat every family alike.
//
// Families (CONVENTIONS.md section 3), with single-hemisphere functions
// S_a(u) = Y_n^|m|(theta) Phi_m(phi) (Y = T for HSH, Z for Zernike):
//
// - anisotropic (helmholtz-hsh, eqs. 7-8; zernike-aniso), single indices a <= b:
//     B_ab = (S_a(u_i) S_b(u_o) + S_b(u_i) S_a(u_o)) / sqrt(2 + 2 delta_ab)
//   complement (a < b): (S_a(u_i) S_b(u_o) - S_b(u_i) S_a(u_o)) / sqrt(2)
// - isotropic (isotropic-hsh; zernike-iso), 0 <= m <= n <= p, same m:
//     B_mnp = c_m (Y_n^m(t_i) Y_p^m(t_o) + Y_p^m(t_i) Y_n^m(t_o)) cos(m dphi)
//             / sqrt(2 + 2 delta_np),   dphi = phi_o - phi_i,
//   c_0 = 1, c_m = sqrt(2); complement (n < p) with a minus and / sqrt(2).
//
// - half/difference (halfdiff-hsh, isotropic), in the Rusinkiewicz angles of
//   halfdiff.h, for n, p <= N and 0 <= q <= p:
//     D_npq = sqrt(2 pi) T_n^0(theta_h) c_q T_p^q(theta_d) cos(q phi_d),
//   q even (reciprocal: swapping u_i and u_o adds pi to phi_d), q odd for
//   the complement; stored as (n, 0, p, q), (N+1) sum_{p<=N} (floor(p/2)+1)
//   functions. Reciprocity and anti-reciprocity hold bit-exactly (both orders
//   of a pair are evaluated from the same canonical one).
//
// The first four are orthonormal on Omega x Omega (d omega_i d omega_o).
// halfdiff-hsh is orthonormal w.r.t. sin(theta_h) d theta_h d omega_d on the
// whole (h, d) domain, of which only a part maps to pairs above the horizon:
// on Omega x Omega it is a least-squares basis, not an orthonormal one; its
// Evaluate also accepts directions below the horizon (theta in (pi/2, pi]),
// so it can be checked on that whole domain. Each function
// is named by (n, m, p, q): a = (n, m), b = (p, q); isotropic (n, m, p, m).
// Its order is max(n, p); functions are sorted by order so that the order-N
// model is a prefix of the order-(N+1) model (size_at_order).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "hsh/direction.h"
#include "hsh/family.h"

namespace hsh {

struct BasisIndex {
  int n = 0, m = 0, p = 0, q = 0;
  int order() const { return n > p ? n : p; }
  bool operator==(const BasisIndex& o) const {
    return n == o.n && m == o.m && p == o.p && q == o.q;
  }
};

class Basis {
 public:
  virtual ~Basis() = default;

  Family family() const { return family_; }
  Part part() const { return part_; }
  int order() const { return order_; }
  int size() const { return static_cast<int>(index_.size()); }
  const std::vector<BasisIndex>& index() const { return index_; }
  // Number of functions of order <= n (a prefix of index()); n <= order().
  int size_at_order(int n) const;

  // Batch evaluation, the hot path: rows of the design matrix for pairs
  // [begin, begin + count) of `x`, written to out(r, j) = B_j(x[begin + r]).
  // `out` must be count x size() (column-major, any outer stride).
  virtual void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                        Eigen::Ref<Eigen::MatrixXd> out) const = 0;
  // Convenience: the whole S x size() matrix.
  Eigen::MatrixXd Evaluate(const DirectionPairs& x) const;
  // One function at one pair through the slow reference evaluators
  // (factorial formulas); for tests and the stability study.
  virtual double EvaluateReference(int j, const Direction& in, const Direction& out) const = 0;

  std::string name() const;  // e.g. "isotropic-hsh order 4 (35 functions)"

 protected:
  Basis(Family family, Part part, int order) : family_(family), part_(part), order_(order) {}
  std::vector<BasisIndex> index_;
  std::vector<int> prefix_;  // prefix_[n] = size_at_order(n)

 private:
  Family family_;
  Part part_;
  int order_;
};

// Largest order accepted by MakeBasis (recurrences are tested to this order).
constexpr int kMaxOrder = 100;

// The basis of `family` and `part` with all functions of order <= `order`.
std::unique_ptr<Basis> MakeBasis(Family family, int order, Part part = Part::kReciprocal);

// Number of functions without building the basis (dimension formulas:
// helmholtz-hsh K(K+1)/2 with K = (N+1)^2; isotropic-hsh (N+1)(N+2)(N+3)/6;
// halfdiff-hsh (N+1) sum_{p<=N} (floor(p/2)+1), complement odd q instead).
int BasisSize(Family family, int order, Part part = Part::kReciprocal);

}  // namespace hsh
