// hshfit basis DIRECTIONS.csv --basis F --order N [--part complement] [--theta-h-warp G] [-o OUT.csv] [--json]
// Values of every function of a basis at the direction pairs of a CSV
// (theta_i, phi_i, theta_o, phi_o in radians), one column per function headed
// n:m:p:q (CONVENTIONS 7). Without -o the CSV goes to stdout (unless --json).
#include <iostream>
#include <sstream>

#include "cli.h"
#include "cli_data.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/csv_table.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"
#include "validators.h"

namespace hshfit::cli {
namespace {

struct BasisOptions {
  std::string input, output, basis = "isotropic-hsh", part = "reciprocal";
  int order = 2;
  double theta_h_warp = 1.0;
  bool json = false;
};

int RunBasis(const BasisOptions& o) {
  const auto family = hsh::FamilyFromString(o.basis);
  const auto part = hsh::PartFromString(o.part);
  if (!o.output.empty()) RefuseOverwritingInput(o.output, {o.input});
  const CsvTable t = ReadCsvTable(o.input);
  Measurements m;  // reuse its validation of angles
  const Eigen::Index n = t.data.rows();
  m.x.resize(n);
  m.x.theta_i = t.data.col(t.Column("theta_i"));
  m.x.phi_i = t.data.col(t.Column("phi_i"));
  m.x.theta_o = t.data.col(t.Column("theta_o"));
  m.x.phi_o = t.data.col(t.Column("phi_o"));
  m.value = Eigen::MatrixXd::Zero(n, 1);
  m.channels = {"none"};
  m.Validate(o.input);
  if (const std::string why = ThetaHWarpProblem(family, o.theta_h_warp); !why.empty())
    throw CLI::ValidationError("--theta-h-warp", why);
  const auto basis = hsh::MakeBasis(family, o.order, part, o.theta_h_warp);
  const Eigen::MatrixXd values = basis->Evaluate(m.x);
  std::vector<std::string> header;
  for (const auto& b : basis->index())
    header.push_back(std::to_string(b.n) + ":" + std::to_string(b.m) + ":" + std::to_string(b.p) +
                     ":" + std::to_string(b.q));
  if (!o.output.empty()) {
    WriteCsvTable(o.output, header, values);
  } else if (!o.json) {
    std::cout << FormatCsvTable(header, values);
    return 0;
  }
  nlohmann::json j = {{"n_functions", basis->size()}, {"n_samples", n}, {"basis", o.basis},
                      {"order", o.order}, {"part", o.part}, {"theta_h_warp", o.theta_h_warp}};
  Emit(o.json, j,
       basis->name() + " at " + std::to_string(n) + " direction pairs -> " + o.output + "\n");
  return 0;
}

}  // namespace

void RegisterBasis(CLI::App& app, Runner* run) {
  auto o = std::make_shared<BasisOptions>();
  auto* sub = app.add_subcommand("basis", "evaluate a basis family at direction pairs from a CSV");
  sub->add_option("input", o->input, "CSV with theta_i, phi_i, theta_o, phi_o (radians)")->required();
  sub->add_option("-o,--output", o->output, "output CSV (default: stdout)");
  sub->add_option("--basis", o->basis, "basis family")->capture_default_str()->check(NameOf(hsh::FamilyFromString));
  sub->add_option("--order", o->order, "order N")->capture_default_str()->check(CLI::Range(0, hsh::kMaxOrder));
  sub->add_option("--part", o->part, "reciprocal or complement")->capture_default_str()->check(NameOf(hsh::PartFromString));
  sub->add_option("--theta-h-warp", o->theta_h_warp,
                  "half/difference families: theta_h enters as (pi/2) (theta_h / (pi/2))^G, 0 < G <= 1")
      ->capture_default_str();
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunBasis(*o); }; });
}

}  // namespace hshfit::cli
