#include "hshfit/selected_fit.h"

namespace hshfit {

void ApplySelection(const AutoReport& ar, FitOptions* f) {
  f->family = ar.chosen.family;
  f->order = ar.chosen.order;
  f->target = ar.chosen.target;
  f->regulariser = Regulariser::kSmoothness;
  f->lambda_rule = LambdaRule::kFixed;
  f->lambda = ar.chosen.lambda;
  f->fold_kind = ar.fold_kind;
  f->folds = ar.n_folds;
  f->validate = true;
  if (ar.chosen.n_coefficients > 1 && f->solver.solver == Solver::kQr) f->solver.solver = Solver::kCod;
  f->validation_fold = ar.fold;  // held-out errors over the selection's own folds
  if (ar.pruning.n_after < ar.pruning.n_before) f->columns = ar.pruning.kept;
}

}  // namespace hshfit
