#include "internal/basis_values.h"

#include <vector>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"

namespace hshfit::internal {

Eigen::MatrixXd BasisValues(const hsh::Basis& basis, const hsh::DirectionPairs& x, const Eigen::MatrixXd& c) {
  HSH_CHECK(c.rows() == basis.size(), "basis values: the coefficients must have one row per function");
  Eigen::MatrixXd v(x.size(), c.cols());
  std::vector<Eigen::MatrixXd> buffer(static_cast<size_t>(RowBlockThreads(x.size())));
  ForEachRowBlock(x.size(), kBasisValueRows, [&](Eigen::Index r, Eigen::Index n, int t) {
    Eigen::MatrixXd& D = buffer[static_cast<size_t>(t)];
    if (D.rows() != kBasisValueRows) D.resize(kBasisValueRows, basis.size());
    basis.Evaluate(x, r, n, D.topRows(n));
    v.middleRows(r, n).noalias() = D.topRows(n) * c;
  });
  return v;
}

}  // namespace hshfit::internal
