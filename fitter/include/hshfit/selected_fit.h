// The fit options of a model selection's choice: what `hshfit fit --auto`
// (and hshfit.fit(auto=True)) fits after SelectModel.
#pragma once

#include "hshfit/fit.h"
#include "hshfit/model_selection.h"

namespace hshfit {

// Sets family, order, target, smoothness penalty and lambda to the chosen
// candidate's, validates over the selection's own folds, keeps the pruned
// functions, and (for more than one coefficient) replaces the default qr
// solver by cod. Other options of *f are kept.
void ApplySelection(const AutoReport& ar, FitOptions* f);

}  // namespace hshfit
