// Private: Fit() (fit.h) with the constrained solver of an earlier
// computation on the same data, whose constraint sets and warm starts
// (plausible_fit.h) it reuses: model selection's for its chosen model
// (FitChosen, model_selection.h). The solver is used when it serves the
// fit's basis, target and max_albedo (PlausibleSolver::Serves), else (or
// when null) the fit makes its own, as Fit() does. The result is Fit()'s to
// the constrained solve's tolerances (a warm start reaches the same
// optimum by another path).
#pragma once

#include "hshfit/fit.h"
#include "internal/plausible_fit.h"

namespace hshfit::internal {

FitReport FitWithPlausibleSolver(const Measurements& data, const FitOptions& options, PlausibleSolver* solver);

}  // namespace hshfit::internal
