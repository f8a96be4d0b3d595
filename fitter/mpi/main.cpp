// hshfit-mpi: fits across MPI ranks (mpirun -np R hshfit-mpi fit|batch ...).
// Only this file turns errors into exit statuses (every rank returns the
// same one): 0 success, 1 bad input or failed fit, 2 bad usage. Messages
// come from rank 0 only.
#include <mpi.h>

#include <cstdlib>
#include <iostream>
#include <string>

#include "commands.h"
#include "fit_flags.h"
#include "hsh/error.h"
#include "mpi_comm.h"

extern "C" void openblas_set_num_threads(int);

namespace hshfit::mpi {
namespace {
std::string g_command_line;
}
const std::string& CommandLine() { return g_command_line; }

void SetThreadsPerRank(int threads_flag) {
  int threads = threads_flag;
  if (threads <= 0) {
    const char* env = std::getenv("HSHFIT_THREADS");
    threads = env && std::atoi(env) >= 1 ? std::atoi(env) : 1;
  }
  setenv("HSHFIT_THREADS", std::to_string(threads).c_str(), 1);
  openblas_set_num_threads(threads);
}

}  // namespace hshfit::mpi

int main(int argc, char** argv) {
  using namespace hshfit::mpi;
  MPI_Init(&argc, &argv);
  for (int i = 0; i < argc; ++i) {
    if (i) g_command_line += ' ';
    g_command_line += argv[i];
  }
  const bool root = Rank() == 0;
  int status = 0;
  CLI::App app{"hshfit-mpi " HSHFIT_VERSION ": reciprocal hemispherical-harmonic fits across MPI ranks"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hshfit-mpi " HSHFIT_VERSION);
  Runner run;
  RegisterFit(app, &run);
  RegisterBatch(app, &run);
  RegisterTexels(app, &run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version (exit code 0) print on rank 0; usage errors exit 2.
    if (root) status = app.exit(e);
    else status = e.get_exit_code() == 0 ? 0 : 2;
    if (status != 0) status = 2;
    MPI_Finalize();
    return status;
  }
  try {
    status = run ? run() : 2;
  } catch (const CLI::Error& e) {
    if (root) std::cerr << "hshfit-mpi: usage error: " << e.what() << "\n";
    status = 2;
  } catch (const hsh::Error& e) {
    if (root) std::cerr << "hshfit-mpi: error: " << e.what() << "\n";
    status = 1;
  } catch (const std::exception& e) {
    if (root) std::cerr << "hshfit-mpi: internal error: " << e.what() << "\n";
    status = 1;
  }
  MPI_Finalize();
  return status;
}
