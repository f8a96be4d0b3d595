#include "hshfit/model_evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/measurements.h"

namespace hshfit {

Eigen::VectorXd CosCos(const hsh::DirectionPairs& x) {
  Eigen::VectorXd cc(x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s)
    cc[s] = std::max(std::cos(x.theta_i[s]), 1e-6) * std::max(std::cos(x.theta_o[s]), 1e-6);
  return cc;
}

Eigen::VectorXd TargetFactor(const hsh::DirectionPairs& x, Target target) {
  switch (target) {
    case Target::kBrdf:
      return Eigen::VectorXd::Ones(x.size());
    case Target::kBrdfCosCos:
      return CosCos(x);
    case Target::kBrdfCosCosSoft:
      break;
  }
  const auto soft = [](double theta) {
    const double c = std::max(std::cos(theta), 0.0);
    return std::sqrt(c * c + kSoftCosEps * kSoftCosEps);
  };
  Eigen::VectorXd k(x.size());
  for (Eigen::Index s = 0; s < x.size(); ++s) k[s] = soft(x.theta_i[s]) * soft(x.theta_o[s]);
  return k;
}

namespace {

// Entry checks of the Predict functions (library users pass any Model):
// hsh::Error naming `where`.
void CheckModel(const Model& model, const char* where, bool coefficients) {
  const int K = model.n_coefficients();
  if (K == 0) throw hsh::Error(std::string(where) + ": the model has no functions (Model::index is empty)");
  if (!coefficients) return;
  if (model.coefficients.rows() != K || model.coefficients.cols() == 0)
    throw hsh::Error(std::string(where) + ": Model::coefficients is " + std::to_string(model.coefficients.rows()) +
                     " x " + std::to_string(model.coefficients.cols()) + ", expected " + std::to_string(K) +
                     " x C with C >= 1 (one row per Model::index entry)");
  if (!model.channels.empty() && static_cast<Eigen::Index>(model.channels.size()) != model.coefficients.cols())
    throw hsh::Error(std::string(where) + ": " + std::to_string(model.channels.size()) + " Model::channels for " +
                     std::to_string(model.coefficients.cols()) + " coefficient columns");
  if (!model.coefficients.allFinite()) throw hsh::Error(std::string(where) + ": Model::coefficients are not all finite");
}

}  // namespace

Eigen::MatrixXd ModelDesignMatrix(const Model& model, const hsh::DirectionPairs& x) {
  CheckModel(model, "ModelDesignMatrix", false);
  ValidateDirections(x, "ModelDesignMatrix");
  const auto basis = model.MakeBasis();
  const auto& full = basis->index();
  const int K = model.n_coefficients();
  // Fast path: the model's functions are a prefix of the basis.
  bool prefix = K <= basis->size();
  for (int j = 0; prefix && j < K; ++j) prefix = full[j] == model.index[j];
  const Eigen::MatrixXd A = BuildDesignMatrix(*basis, x);
  if (prefix) return K == basis->size() ? A : Eigen::MatrixXd(A.leftCols(K));
  std::map<std::tuple<int, int, int, int>, int> where;
  for (int j = 0; j < basis->size(); ++j) where[{full[j].n, full[j].m, full[j].p, full[j].q}] = j;
  Eigen::MatrixXd sub(x.size(), K);
  for (int j = 0; j < K; ++j) {
    const auto& b = model.index[j];
    const auto it = where.find({b.n, b.m, b.p, b.q});
    if (it == where.end()) throw hsh::Error("model function (" + std::to_string(b.n) + ", " + std::to_string(b.m) + ", " + std::to_string(b.p) + ", " + std::to_string(b.q) + ") is not in its basis");
    sub.col(j) = A.col(it->second);
  }
  return sub;
}

Eigen::MatrixXd PredictBrdf(const Model& model, const hsh::DirectionPairs& x) {
  // Predicted row block by row block without holding the design (S x K:
  // 2.9 GB for the anisotropic physical-check grid at K = 1225).
  // A subset model (pruned) is the full basis with zeros for the dropped
  // functions' coefficients: streamed the same way.
  CheckModel(model, "PredictBrdf", true);
  ValidateDirections(x, "PredictBrdf");
  const auto basis = model.MakeBasis();
  Eigen::MatrixXd coefficients = model.coefficients;
  if (basis->index() != model.index) {
    std::map<std::tuple<int, int, int, int>, int> where;
    for (int j = 0; j < basis->size(); ++j) {
      const auto& b = basis->index()[j];
      where[{b.n, b.m, b.p, b.q}] = j;
    }
    coefficients = Eigen::MatrixXd::Zero(basis->size(), model.n_channels());
    for (int k = 0; k < model.n_coefficients(); ++k) {
      const auto& b = model.index[k];
      coefficients.row(where.at({b.n, b.m, b.p, b.q})) = model.coefficients.row(k);  // MakeBasis checked the index
    }
  }
  Eigen::MatrixXd f = PredictRows(*basis, x, coefficients);
  if (model.link == Link::kLog) f = f.array().exp().matrix();
  if (model.target != Target::kBrdf) f = TargetFactor(x, model.target).cwiseInverse().asDiagonal() * f;
  return f;
}

Eigen::MatrixXd PredictionStandardError(const Model& model, const hsh::DirectionPairs& x) {
  const int K = model.n_coefficients();
  if (model.covariance.rows() != K || model.sigma2.size() != model.n_channels()) return {};
  CheckModel(model, "PredictionStandardError", true);
  if (model.covariance.cols() != K || !model.covariance.allFinite() || !model.sigma2.allFinite())
    throw hsh::Error("PredictionStandardError: Model::covariance must be K x K and finite, and Model::sigma2 finite");
  const Eigen::MatrixXd A = ModelDesignMatrix(model, x);
  // a^T Cov a for every row at once: rowwise sum of (A Cov) .* A.
  const Eigen::VectorXd q = ((A * model.covariance).cwiseProduct(A)).rowwise().sum().cwiseMax(0.0);
  Eigen::MatrixXd se(x.size(), model.n_channels());
  for (int c = 0; c < model.n_channels(); ++c) se.col(c) = (q * model.sigma2[c]).cwiseSqrt();
  // Log link: the covariance is that of eta = A c; y = exp(eta), to first
  // order se(y) = y se(eta).
  if (model.link == Link::kLog) se = se.cwiseProduct(Eigen::MatrixXd((A * model.coefficients).array().exp().matrix()));
  if (model.target != Target::kBrdf) se = TargetFactor(x, model.target).cwiseInverse().asDiagonal() * se;
  return se;
}

}  // namespace hshfit
