#include "hshfit/subset_basis.h"

#include <algorithm>
#include <map>
#include <tuple>

#include "hsh/error.h"

namespace hshfit {

SubsetBasis::SubsetBasis(std::unique_ptr<hsh::Basis> full, const std::vector<hsh::BasisIndex>& keep)
    : hsh::Basis(full->family(), full->part(), full->order(), full->theta_h_warp(), full->degree_caps()), full_(std::move(full)) {
  if (keep.empty()) throw hsh::Error("subset of " + full_->name() + ": no function kept");
  std::map<std::tuple<int, int, int, int>, int> where;
  for (int j = 0; j < full_->size(); ++j) {
    const auto& b = full_->index()[j];
    where[{b.n, b.m, b.p, b.q}] = j;
  }
  for (const auto& b : keep) {
    const auto it = where.find({b.n, b.m, b.p, b.q});
    const std::string name = "(" + std::to_string(b.n) + ", " + std::to_string(b.m) + ", " + std::to_string(b.p) +
                             ", " + std::to_string(b.q) + ")";
    if (it == where.end()) throw hsh::Error("subset entry " + name + " is not a function of " + full_->name());
    columns_.push_back(it->second);
  }
  std::sort(columns_.begin(), columns_.end());
  if (std::adjacent_find(columns_.begin(), columns_.end()) != columns_.end())
    throw hsh::Error("subset of " + full_->name() + ": a function is listed twice");
  prefix_.assign(order() + 1, 0);
  for (int c : columns_) {
    index_.push_back(full_->index()[c]);
    prefix_[index_.back().order()]++;
  }
  for (int n = 1; n <= order(); ++n) prefix_[n] += prefix_[n - 1];
}

void SubsetBasis::Evaluate(const hsh::DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                           Eigen::Ref<Eigen::MatrixXd> out) const {
  HSH_CHECK(out.rows() == count && out.cols() == size(), "output block has the wrong shape");
  thread_local Eigen::MatrixXd scratch;
  scratch.resize(count, full_->size());
  full_->Evaluate(x, begin, count, scratch);
  for (int j = 0; j < size(); ++j) out.col(j) = scratch.col(columns_[j]);
}

double SubsetBasis::EvaluateReference(int j, const hsh::Direction& in, const hsh::Direction& out) const {
  HSH_CHECK(j >= 0 && j < size(), "function index out of range");
  return full_->EvaluateReference(columns_[j], in, out);
}

std::unique_ptr<hsh::Basis> MakeSubsetBasis(hsh::Family family, int order, const std::vector<hsh::BasisIndex>& keep,
                                            double theta_h_warp, hsh::DegreeCaps caps) {
  return std::make_unique<SubsetBasis>(hsh::MakeBasis(family, order, hsh::Part::kReciprocal, theta_h_warp, caps),
                                       keep);
}

}  // namespace hshfit
