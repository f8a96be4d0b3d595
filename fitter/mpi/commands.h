// Private to hshfit-mpi: its subcommands (cmd_<name>.cpp), each adding
// itself to the CLI11 app and storing its work in *run when chosen; the work
// is collective (every rank runs it) and returns the exit status, equal on
// every rank.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace hshfit::mpi {

using Runner = std::function<int()>;

void RegisterFit(CLI::App& app, Runner* run);
void RegisterBatch(CLI::App& app, Runner* run);
void RegisterTexels(CLI::App& app, Runner* run);

// Worker threads per rank: --threads when given, else HSHFIT_THREADS when
// set, else 1 (ranks, not threads, share the cores); exported as
// HSHFIT_THREADS and applied to OpenBLAS.
void SetThreadsPerRank(int threads_flag);

}  // namespace hshfit::mpi
