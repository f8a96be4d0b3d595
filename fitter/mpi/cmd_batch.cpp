// hshfit-mpi batch FILE... --out-dir DIR [fit options] [--json]: whole
// files fitted round-robin across the ranks (file k on rank k mod R), each
// with the single-process Fit, one model DIR/<stem>.model.h5 per file
// (written atomically: a failed file leaves no output). Rank 0 prints one
// summary line per file in input order; the exit status is 1 when any file
// failed, and stderr names the failed files.
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "commands.h"
#include "fit_flags.h"
#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "hshfit/model_file.h"
#include "mpi_comm.h"

namespace hshfit::mpi {
namespace {

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string out_dir;
  FitFlags flags;
};

std::string OutputFor(const std::string& input, const std::string& dir) {
  return (std::filesystem::path(dir) / (std::filesystem::path(input).stem().string() + ".model.h5")).string();
}

int RunBatch(const BatchArgs& a) {
  SetThreadsPerRank(a.flags.threads);
  FitOptions options;
  Together([&] {
    options = ToFitOptions(a.flags);
    std::set<std::string> outputs;
    for (const auto& in : a.inputs) {
      const std::string out = OutputFor(in, a.out_dir);
      if (!outputs.insert(out).second)
        throw CLI::ValidationError("two inputs map to the same model file " + out + ": rename one");
      for (const auto& other : a.inputs)
        if (std::filesystem::path(other).lexically_normal() == std::filesystem::path(out).lexically_normal())
          throw hsh::Error(out + ": refusing to overwrite an input file");
    }
    std::filesystem::create_directories(a.out_dir);
  });

  // This rank's files.
  nlohmann::json mine = nlohmann::json::array();
  for (size_t k = static_cast<size_t>(Rank()); k < a.inputs.size(); k += static_cast<size_t>(Size())) {
    const std::string& in = a.inputs[k];
    nlohmann::json e{{"index", k}, {"input", in}, {"rank", Rank()}};
    try {
      Measurements data = ReadMeasurements(in);
      if (!a.flags.channel.empty()) data = data.Channel(data.ChannelIndex(a.flags.channel));
      FitReport r = Fit(data, options);
      AddProvenance(&r.model, in);
      const std::string out = OutputFor(in, a.out_dir);
      WriteModel(out, r.model);
      e["ok"] = true;
      e["output"] = out;
      e["summary"] = r.BriefReport();
      e["fit"] = FitReportJson(r);
    } catch (const std::exception& ex) {
      e["ok"] = false;
      e["error"] = ex.what();
    }
    mine.push_back(e);
  }

  const std::vector<std::string> parts = GatherToRoot(mine.dump());
  int status = 0;
  if (Rank() == 0) {
    std::vector<nlohmann::json> files(a.inputs.size());
    for (const auto& p : parts)
      for (const auto& e : nlohmann::json::parse(p)) files[e["index"].get<size_t>()] = e;
    std::vector<std::string> failed;
    for (const auto& e : files)
      if (!e["ok"].get<bool>()) failed.push_back(e["input"].get<std::string>());
    if (a.flags.json) {
      std::cout << nlohmann::json{{"files", files}, {"n_files", files.size()}, {"n_failed", failed.size()},
                                  {"ranks", Size()}}
                       .dump()
                << std::endl;
    } else {
      for (const auto& e : files) {
        if (e["ok"].get<bool>())
          std::cout << e["input"].get<std::string>() << ": " << e["summary"].get<std::string>() << " -> "
                    << e["output"].get<std::string>() << "\n";
        else
          std::cout << e["input"].get<std::string>() << ": FAILED: " << e["error"].get<std::string>() << "\n";
      }
      std::cout << std::flush;
    }
    if (!failed.empty()) {
      std::string names;
      for (const auto& f : failed) names += (names.empty() ? "" : ", ") + f;
      std::cerr << "hshfit-mpi: error: " << failed.size() << " of " << files.size() << " files failed: " << names
                << std::endl;
      status = 1;
    }
  }
  Eigen::MatrixXd s(1, 1);
  s(0, 0) = status;
  Broadcast(&s);
  return static_cast<int>(s(0, 0));
}

}  // namespace

void RegisterBatch(CLI::App& app, Runner* run) {
  auto a = std::make_shared<BatchArgs>();
  auto* sub = app.add_subcommand("batch", "fit many measurement files, whole files spread over the ranks");
  sub->add_option("inputs", a->inputs, "measurement files (HDF5)")->required();
  sub->add_option("--out-dir", a->out_dir, "directory for the model files (<stem>.model.h5)")->required();
  AddFitFlags(sub, &a->flags, "qr");
  sub->callback([a, run] { *run = [a] { return RunBatch(*a); }; });
}

}  // namespace hshfit::mpi
