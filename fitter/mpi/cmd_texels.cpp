// hshfit-mpi texels SET.h5 -o MODELS.h5 [fit options] [--allow-failed]
// [--json]: the texels of a spatially varying set (texel_set.h) fitted
// across the ranks, each texel on its own with the single-process Fit in one
// shared basis. Rank r fits a contiguous range of texels holding about S / R
// samples (one hyperslab read); rank 0 gathers the models and writes one
// texel-models file (texel_models.h, atomically).
//
// A texel that cannot be fitted (no or too few samples, singular problem)
// fails the command: exit status 1, the failed texels named on stderr, no
// output. With --allow-failed the others are written (failed rows NaN,
// /texels/ok = 0) and stderr warns. Bad rows in the file fail it with the
// file and row named.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.h"
#include "fit_flags.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/texel_fit.h"
#include "hshfit/texel_models.h"
#include "mpi_comm.h"

namespace hshfit::mpi {
namespace {

struct TexelArgs {
  std::string input, output;
  FitFlags flags;
  bool allow_failed = false;
};

// How many failed texels stderr and the JSON name (the count is always given).
constexpr size_t kFailuresShown = 10;

// A slice of texel models as a JSON header (shapes, flags, errors, the
// shared basis) and a blob of its doubles, for GatherToRoot.
void Pack(const TexelModels& t, std::string* header, std::string* blob) {
  nlohmann::json h{{"first", t.first_texel},
                   {"n", t.n_texels()},
                   {"kc", t.coefficients.cols()},
                   {"c", t.train_rms.cols()},
                   {"ok", std::vector<int>(t.ok.data(), t.ok.data() + t.ok.size())},
                   {"n_samples", std::vector<int>(t.n_samples.data(), t.n_samples.data() + t.n_samples.size())}};
  nlohmann::json errors = nlohmann::json::object();
  for (size_t j = 0; j < t.errors.size(); ++j)
    if (!t.errors[j].empty()) errors[std::to_string(j)] = t.errors[j];
  h["errors"] = errors;
  if (t.model.n_coefficients() > 0) {
    nlohmann::json index = nlohmann::json::array();
    for (const auto& i : t.model.index) index.push_back({i.n, i.m, i.p, i.q});
    h["model"] = {{"basis", hsh::ToString(t.model.family)}, {"order", t.model.order},
                  {"target", ToString(t.model.target)},     {"channels", t.model.channels},
                  {"solver", t.model.solver},               {"lambda", t.model.lambda},
                  {"index", index}};
  }
  *header = h.dump();
  const Eigen::MatrixXd* parts[] = {&t.coefficients, &t.train_rms, &t.train_rel_rms};
  blob->clear();
  for (const Eigen::MatrixXd* m : parts)
    blob->append(reinterpret_cast<const char*>(m->data()), sizeof(double) * static_cast<size_t>(m->size()));
  for (const Eigen::VectorXd* v : {&t.lambda, &t.min_value, &t.albedo_max, &t.far_fraction})
    blob->append(reinterpret_cast<const char*>(v->data()), sizeof(double) * static_cast<size_t>(v->size()));
}

TexelModels Unpack(const std::string& header, const std::string& blob) {
  const nlohmann::json h = nlohmann::json::parse(header);
  TexelModels t;
  t.first_texel = h["first"].get<Eigen::Index>();
  const Eigen::Index n = h["n"].get<Eigen::Index>(), kc = h["kc"].get<Eigen::Index>(),
                     c = h["c"].get<Eigen::Index>();
  const std::vector<int> ok = h["ok"], n_samples = h["n_samples"];
  t.ok = Eigen::Map<const Eigen::VectorXi>(ok.data(), n);
  t.n_samples = Eigen::Map<const Eigen::VectorXi>(n_samples.data(), n);
  t.errors.assign(static_cast<size_t>(n), "");
  for (const auto& [j, e] : h["errors"].items()) t.errors[std::stoul(j)] = e.get<std::string>();
  if (h.contains("model")) {
    const auto& m = h["model"];
    t.model.family = hsh::FamilyFromString(m["basis"].get<std::string>());
    t.model.order = m["order"].get<int>();
    t.model.target = TargetFromString(m["target"].get<std::string>());
    t.model.channels = m["channels"].get<std::vector<std::string>>();
    t.model.solver = m["solver"].get<std::string>();
    t.model.lambda = m["lambda"].get<double>();
    for (const auto& i : m["index"]) t.model.index.push_back({i[0], i[1], i[2], i[3]});
  }
  const char* p = blob.data();
  auto take = [&](Eigen::MatrixXd* m, Eigen::Index rows, Eigen::Index cols) {
    m->resize(rows, cols);
    std::memcpy(m->data(), p, sizeof(double) * static_cast<size_t>(rows * cols));
    p += sizeof(double) * static_cast<size_t>(rows * cols);
  };
  take(&t.coefficients, n, kc);
  take(&t.train_rms, n, c);
  take(&t.train_rel_rms, n, c);
  Eigen::MatrixXd column;
  for (Eigen::VectorXd* v : {&t.lambda, &t.min_value, &t.albedo_max, &t.far_fraction}) {
    take(&column, n, 1);
    *v = column.col(0);
  }
  HSH_CHECK(p == blob.data() + blob.size(), "texel slice blob size mismatch");
  return t;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int RunTexels(const TexelArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  SetThreadsPerRank(a.flags.threads);
  FitOptions options;
  TexelLayout layout;
  std::vector<Eigen::Index> split;
  Together([&] {
    namespace fs = std::filesystem;
    if (fs::path(a.output).lexically_normal() == fs::path(a.input).lexically_normal() ||
        (fs::exists(a.output) && fs::exists(a.input) && fs::equivalent(a.output, a.input)))
      throw hsh::Error(a.output + ": refusing to overwrite the input file");
    options = ToFitOptions(a.flags);
    layout = ReadTexelLayout(a.input);
    split = SplitTexels(layout, Size());
  });
  TexelModels mine;
  const size_t r = static_cast<size_t>(Rank());
  Together([&] { mine = FitTexels(a.input, layout, split[r], split[r + 1], options, a.flags.channel); });
  std::string header, blob;
  Together([&] {
    Pack(mine, &header, &blob);
    // MPI counts are int: one rank's models travel in one message.
    if (blob.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
      throw hsh::Error(a.input + ": " + std::to_string(mine.n_texels()) +
                       " texels' models on one rank exceed 2 GB, the largest MPI message: use more ranks");
  });
  const std::vector<std::string> headers = GatherToRoot(header), blobs = GatherToRoot(blob);

  Together([&] {
    if (Rank() != 0) return;
    std::vector<TexelModels> slices;
    for (size_t k = 0; k < headers.size(); ++k) slices.push_back(Unpack(headers[k], blobs[k]));
    TexelModels all = JoinTexelModels(slices);
    all.width = layout.width;
    std::vector<std::string> failed;
    for (const auto& e : all.errors)
      if (!e.empty()) failed.push_back(e);
    const Eigen::Index n = all.n_texels();
    auto name_failures = [&] {
      std::string s;
      for (size_t k = 0; k < std::min(failed.size(), kFailuresShown); ++k) s += "\n  " + failed[k];
      if (failed.size() > kFailuresShown) s += "\n  ... and " + std::to_string(failed.size() - kFailuresShown) + " more";
      return s;
    };
    if (static_cast<Eigen::Index>(failed.size()) == n)
      throw hsh::Error(a.input + ": none of the " + std::to_string(n) + " texels could be fitted:" + name_failures());
    if (!failed.empty() && !a.allow_failed)
      throw hsh::Error(a.input + ": " + std::to_string(failed.size()) + " of " + std::to_string(n) +
                       " texels could not be fitted (nothing written; --allow-failed writes the others):" +
                       name_failures());
    AddProvenance(&all.model, a.input);
    all.model.numbers["mpi_ranks"] = Size();
    WriteTexelModels(a.output, all);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::vector<double> rel;
    for (Eigen::Index t = 0; t < n; ++t)
      if (all.ok[t]) rel.push_back(all.train_rel_rms.row(t).mean());
    const Eigen::Index samples = all.n_samples.cast<Eigen::Index>().sum();
    // The physical checks of the texels' models (NaN where not run).
    Eigen::Index checked = 0, negative = 0, bright = 0, lowest = -1, brightest = -1;
    for (Eigen::Index t = 0; t < n; ++t) {
      if (!all.ok[t] || !std::isfinite(all.min_value[t])) continue;
      ++checked;
      negative += all.min_value[t] < 0;
      bright += all.albedo_max[t] > 1;
      if (lowest < 0 || all.min_value[t] < all.min_value[lowest]) lowest = t;
      if (brightest < 0 || all.albedo_max[t] > all.albedo_max[brightest]) brightest = t;
    }
    nlohmann::json j{{"input", a.input},
                     {"output", a.output},
                     {"basis", hsh::ToString(all.model.family)},
                     {"order", all.model.order},
                     {"n_coefficients", all.model.n_coefficients()},
                     {"channels", all.model.channels},
                     {"n_texels", n},
                     {"n_failed", failed.size()},
                     {"n_samples", samples},
                     {"train_rel_rms_median", Median(rel)},
                     {"ranks", Size()},
                     {"threads_per_rank", WorkerThreads()},
                     {"time_s", seconds},
                     {"texels_per_s", static_cast<double>(n) / seconds}};
    if (checked > 0)
      j["checks"] = {{"n_checked", checked},
                     {"n_negative", negative},
                     {"n_albedo_above_1", bright},
                     {"min_value", all.min_value[lowest]},
                     {"min_value_texel", lowest},
                     {"albedo_max", all.albedo_max[brightest]},
                     {"albedo_max_texel", brightest}};
    j["failed"] = std::vector<std::string>(failed.begin(), failed.begin() + static_cast<std::ptrdiff_t>(
                                                                               std::min(failed.size(), kFailuresShown)));
    if (a.flags.json) {
      std::cout << j.dump() << std::endl;
    } else {
      std::cout << a.input << ": " << n - static_cast<Eigen::Index>(failed.size()) << " of " << n << " texels fitted, "
                << hsh::ToString(all.model.family) << " order " << all.model.order << " ("
                << all.model.n_coefficients() << " coefficients x " << all.model.channels.size()
                << " channel(s)), " << samples << " samples; median train rel_rms " << Median(rel) << "; "
                << seconds << " s on " << Size() << " rank(s) -> " << a.output << std::endl;
    }
    if (!a.flags.quiet && (negative > 0 || bright > 0))
      std::cerr << "hshfit-mpi: warning: physical checks: " << negative << " of " << checked
                << " texels' models go negative somewhere (lowest f " << all.min_value[lowest] << " sr^-1, texel "
                << lowest << "), " << bright << " have a directional albedo above 1 (highest "
                << all.albedo_max[brightest] << ", texel " << brightest
                << "); /texels/min_value and /texels/albedo_max hold every texel's" << std::endl;
    if (!failed.empty())
      std::cerr << "hshfit-mpi: warning: " << failed.size() << " texels not fitted (NaN, /texels/ok = 0):"
                << name_failures() << std::endl;
  });
  return 0;
}

}  // namespace

void RegisterTexels(CLI::App& app, Runner* run) {
  auto a = std::make_shared<TexelArgs>();
  auto* sub = app.add_subcommand("texels", "fit every texel of a spatially varying set, texels spread over the ranks");
  sub->add_option("input", a->input, "texel set (HDF5 measurement file with /texels, docs/TEXELS.md)")->required();
  sub->add_option("-o,--output", a->output, "texel-models file to write (by rank 0)")->required();
  AddFitFlags(sub, &a->flags, "llt");
  sub->add_flag("--allow-failed", a->allow_failed,
                "write the fitted texels even when some fail (their rows NaN, /texels/ok = 0)");
  sub->callback([a, run] { *run = [a] { return RunTexels(*a); }; });
}

}  // namespace hshfit::mpi
