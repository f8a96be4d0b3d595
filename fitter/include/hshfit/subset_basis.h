// A basis restricted to some of its functions: the columns of a pruned model
// (model selection keeps only the functions that pay for themselves).
//
// SubsetBasis(full, keep) has the functions B_j of `full` whose (n, m, p, q)
// are listed in `keep`, in the order of `full` (so still sorted by order, and
// size_at_order(n) counts the kept functions of order <= n). Evaluate runs the
// full basis on each row block and copies the kept columns: a fit of K kept
// functions costs the evaluation of the full basis plus O(S K^2).
#pragma once

#include <memory>
#include <vector>

#include "hsh/basis.h"

namespace hshfit {

class SubsetBasis final : public hsh::Basis {
 public:
  // Throws hsh::Error when an entry of `keep` is not a function of `full`,
  // appears twice, or `keep` is empty.
  SubsetBasis(std::unique_ptr<hsh::Basis> full, const std::vector<hsh::BasisIndex>& keep);

  void Evaluate(const hsh::DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                Eigen::Ref<Eigen::MatrixXd> out) const override;
  using hsh::Basis::Evaluate;
  double EvaluateReference(int j, const hsh::Direction& in, const hsh::Direction& out) const override;

  // Position of kept function j in the full basis.
  const std::vector<int>& columns() const { return columns_; }

 private:
  std::unique_ptr<hsh::Basis> full_;
  std::vector<int> columns_;
};

// The reciprocal basis of `family` at `order` (theta_h warp gamma and
// degree caps, basis.h) restricted to `keep`.
std::unique_ptr<hsh::Basis> MakeSubsetBasis(hsh::Family family, int order, const std::vector<hsh::BasisIndex>& keep,
                                            double theta_h_warp = 1.0, hsh::DegreeCaps caps = {});

}  // namespace hshfit
