// Private to hshfit-mpi: the fit options its subcommands take (the names
// and defaults of `hshfit fit`, CONVENTIONS.md section 7) and the provenance
// attributes. Reports are FitReport's own (BriefReport, report_json.h).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "hshfit/fit.h"
#include "hshfit/report_json.h"

namespace hshfit::mpi {

// The flags' values; every default is the library's FitOptions default.
struct FitFlags {
  FitFlags();
  std::string basis, solver, lambda_rule, regulariser, target, channel;
  int order = 0;
  double lambda = 0, rcond = 0;
  bool no_sigma = false, no_checks = false, no_complement = false, no_covariance = false, quiet = false,
       json = false;
  int threads = 0;  // 0: not given (SetThreadsPerRank falls back to HSHFIT_THREADS, then 1)
};

// Adds the flags to `sub`; `default_solver` is shown as the --solver default.
void AddFitFlags(CLI::App* sub, FitFlags* flags, const std::string& default_solver);
// Validated options (throws hsh::Error).
FitOptions ToFitOptions(const FitFlags& flags);

// Software version, command line, input file and its SHA-256.
void AddProvenance(Model* m, const std::string& input);

// The command line as typed.
const std::string& CommandLine();

}  // namespace hshfit::mpi
