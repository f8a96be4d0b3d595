// Private to hshfit-mpi: the fit options both subcommands take (the names
// and defaults of `hshfit fit`, CONVENTIONS.md section 7), the JSON of a
// fit report with `hshfit fit`'s keys, and the provenance attributes.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "hshfit/fit.h"

namespace hshfit::mpi {

struct FitFlags {
  std::string basis = "isotropic-hsh", solver, lambda_rule = "fixed", regulariser = "ridge", target = "brdf",
              channel;
  int order = 4;
  double lambda = 0, rcond = 1e-12;
  bool no_sigma = false, no_checks = false, no_complement = false, no_covariance = false, quiet = false,
       json = false;
  int threads = 0;  // 0: not given (SetThreadsPerRank falls back to HSHFIT_THREADS, then 1)
};

// Adds the flags to `sub`; `default_solver` is shown as the --solver default.
void AddFitFlags(CLI::App* sub, FitFlags* flags, const std::string& default_solver);
// Validated options (throws hsh::Error).
FitOptions ToFitOptions(const FitFlags& flags);

// The JSON keys of `hshfit fit --json` that a fit from sums produces.
nlohmann::json ReportJson(const FitReport& r, const FitOptions& options);
// One-line summary: basis, order, coefficients, samples, train errors.
std::string ReportLine(const FitReport& r, const FitOptions& options);

// Software version, command line, input file and its SHA-256.
void AddProvenance(Model* m, const std::string& input);

// The command line as typed.
const std::string& CommandLine();

}  // namespace hshfit::mpi
