// hshfit-mpi fit DATA.h5 -o MODEL.h5 [fit options] [--json]: one fit spread
// over all ranks (see distributed_fit.h); rank 0 writes the model file
// (atomically) and prints the summary.
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "distributed_fit.h"
#include "fit_flags.h"
#include "hsh/error.h"
#include "hshfit/model_file.h"
#include "mpi_comm.h"

namespace hshfit::mpi {
namespace {

struct FitArgs {
  std::string input, output;
  FitFlags flags;
};

int RunFit(const FitArgs& a) {
  if (a.output == a.input) throw hsh::Error(a.output + ": refusing to overwrite the input file");
  SetThreadsPerRank(a.flags.threads);
  FitOptions options;
  Together([&] { options = ToFitOptions(a.flags); });
  DistributedFitTimes times;
  FitReport r = DistributedFit(a.input, options, a.flags.channel, &times);
  Together([&] {
    if (Rank() != 0) return;
    AddProvenance(&r.model, a.input);
    r.model.numbers["mpi_ranks"] = Size();
    WriteModel(a.output, r.model);
  });
  if (Rank() == 0) {
    nlohmann::json j = FitReportJson(r);
    j["ranks"] = Size();
    j["threads_per_rank"] = WorkerThreads();
    j["time_read_s"] = times.read_s;
    j["time_accumulate_s"] = times.accumulate_s;
    j["time_combine_s"] = times.combine_s;
    j["output"] = a.output;
    if (a.flags.json) {
      std::cout << j.dump() << std::endl;
    } else {
      std::cout << r.BriefReport() << "\n  " << Size() << " ranks x " << WorkerThreads()
                << " thread(s): read " << times.read_s << " s, accumulate " << times.accumulate_s << " s, combine "
                << times.combine_s << " s, total " << r.time_total_s << " s -> " << a.output << std::endl;
    }
    if (!a.flags.quiet)
      for (const auto& w : r.warnings) std::fprintf(stderr, "hshfit-mpi: warning: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace

void RegisterFit(CLI::App& app, Runner* run) {
  auto a = std::make_shared<FitArgs>();
  auto* sub = app.add_subcommand("fit", "fit one measurement file with its samples spread over the ranks");
  sub->add_option("input", a->input, "measurement file (HDF5, readable by every rank)")->required();
  sub->add_option("-o,--output", a->output, "model file to write (by rank 0)")->required();
  AddFitFlags(sub, &a->flags, "llt");
  sub->callback([a, run] { *run = [a] { return RunFit(*a); }; });
}

}  // namespace hshfit::mpi
