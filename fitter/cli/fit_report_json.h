// The JSON of a fit report, shared by `hshfit fit` and `hshfit-mpi`
// (CONVENTIONS 7 keys basis, order, n_coefficients, lambda, solver,
// train.{rms,nrmse,rel_rms}, time_s, plus the fit's statistics, checks and
// warnings; per channel under `channels`, their mean at the top level).
#pragma once

#include <nlohmann/json.hpp>

#include "hshfit/error_measures.h"
#include "hshfit/fit.h"

namespace hshfit {

nlohmann::json ErrorsJson(const ErrorMeasures& e);

// `written` is the model that was written (it may hold fewer coefficients
// than r.model, e.g. after pruning); its solver attribute is reported.
nlohmann::json FitReportJson(const FitReport& r, const FitOptions& f, const Model& written);

}  // namespace hshfit
