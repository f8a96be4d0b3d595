// fit_stages: where the time of one `hshfit fit` goes, stage by stage.
//
// Usage: fit_stages MEASUREMENTS.h5 BASIS ORDER SOLVER [--no-checks]
//        [--no-complement] [--no-covariance] [--gcv] [--lambda L] [--json]
// Reads the file, runs hshfit::Fit with a progress callback that timestamps
// every stage transition, writes the model to /tmp, and prints the seconds
// per stage (the intervals between stages are the fit's statistics block:
// condition/rank eigenvalues, covariance pseudo-inverse, residuals).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "hsh/error.h"
#include "hshfit/fit.h"
#include "hshfit/measurement_file.h"
#include "hshfit/model_file.h"

using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) try {
  if (argc < 5) {
    std::fprintf(stderr, "usage: fit_stages FILE.h5 BASIS ORDER SOLVER [--no-checks] [--no-complement] "
                         "[--no-covariance] [--fast-stats] [--gcv] [--lambda L] [--json]\n");
    return 2;
  }
  hshfit::FitOptions o;
  o.family = hsh::FamilyFromString(argv[2]);
  o.order = std::stoi(argv[3]);
  o.solver.solver = hshfit::SolverFromString(argv[4]);
  bool json = false;
  for (int k = 5; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--no-checks") o.physical_checks = false;
    else if (a == "--no-complement") o.nonreciprocal_check = false;
    else if (a == "--no-covariance") o.covariance = false;
    else if (a == "--gcv") o.lambda_rule = hshfit::LambdaRule::kGcv;
    else if (a == "--lambda" && k + 1 < argc) o.lambda = std::stod(argv[++k]);
    else if (a == "--json") json = true;
    else throw hsh::Error("unknown option " + a);
  }
  std::vector<std::pair<std::string, double>> marks;
  const auto t0 = Clock::now();
  auto mark = [&](const std::string& what) {
    marks.push_back({what, std::chrono::duration<double>(Clock::now() - t0).count()});
  };
  mark("start");
  const hshfit::Measurements data = hshfit::ReadMeasurements(argv[1]);
  mark("read");
  o.progress = [&](const std::string& stage, double f) { mark(stage + (f == 0.0 ? " >" : " <")); };
  hshfit::FitReport r = hshfit::Fit(data, o);
  mark("fit returned");
  hshfit::WriteModel("/tmp/fit_stages_model.h5", r.model);
  mark("write");
  // Intervals: label each by the stage that was open (or "between" stages).
  std::string prev = marks[0].first;
  double tp = marks[0].second;
  if (json) std::printf("{\"P\": %d, \"S\": %lld, \"stages\": [", int(r.model.n_coefficients()), (long long)r.n_samples);
  for (size_t k = 1; k < marks.size(); ++k) {
    std::string label;
    const std::string& m = marks[k].first;
    if (m == "read") label = "read HDF5";
    else if (m == "write") label = "write HDF5";
    else if (m.size() > 2 && m.compare(m.size() - 2, 2, " <") == 0) label = m.substr(0, m.size() - 2);
    else label = "between (" + prev + " .. " + m + ")";
    const double dt = marks[k].second - tp;
    if (json) std::printf("%s{\"stage\": \"%s\", \"s\": %.4f}", k > 1 ? ", " : "", label.c_str(), dt);
    else std::printf("  %-55s %8.3f s\n", label.c_str(), dt);
    prev = m;
    tp = marks[k].second;
  }
  if (json) std::printf("], \"total_s\": %.4f, \"nrmse\": %.10g}\n", tp, r.channels[0].train.nrmse);
  else std::printf("  %-55s %8.3f s   (P = %d, S = %lld, nrmse %.10g)\n", "total", tp, int(r.model.n_coefficients()),
                   (long long)r.n_samples, r.channels[0].train.nrmse);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "fit_stages: %s\n", e.what());
  return 1;
}
