// hshfit synth -o OUT.h5 [--model M] [model parameters] [--sampling S]
//   [--samples N] [--seed S] [--noise REL] [--with-sigma] [--outliers FRACTION]
//   [--outlier-size FACTOR] [--nonreciprocal EPS] [--cosine-mixup]
//   [--texels T [--width W] [--vary NAME=VALUE,...]] [--json]
// Samples an analytic BRDF (analytic_brdf.h) at the direction pairs of a
// sampler (sampling.h), corrupts the values (corruption.h) and writes a
// measurement file with one channel "value", quantity brdf.
//
// Order of the steps: f = model at the pairs; non-reciprocal perturbation
// (exact violation_l2 = EPS over the samples); cosine mix-up (f cos t_o, still
// labelled brdf); sigma = noise * max(|v|, 1e-6 max |v|) from these values;
// relative noise; outliers. Random streams: the sampler uses --seed, the
// noise --seed + 1, the outliers --seed + 2.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.h"
#include "hsh/angles.h"
#include "validators.h"
#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/measurement_file.h"
#include "hshfit/memory_budget.h"
#include "hshfit/sampling.h"
#include "hshfit/texel_set.h"

namespace hshfit::cli {
namespace {

using hsh::kDegree;
// Lower bound on sigma relative to the largest value: sigma must be > 0.
constexpr double kSigmaFloor = 1e-6;

// Model parameters as options: flag -> parameter name of analytic_brdf.h.
const std::map<std::string, std::string> kParameterFlags = {
    {"--rho-s", "rho_s"}, {"--rho-d", "rho_d"}, {"--m", "m"},         {"--n-ior", "n_ior"},
    {"--m-x", "m_x"},     {"--m-y", "m_y"},     {"--phi-a", "phi_a"}, {"--rho", "rho"},
    {"--sigma", "sigma"},
};

struct SynthOptions {
  std::string output, model = "cook-torrance", sampling = "uniform";
  std::map<std::string, double> flag_values;  // flag -> value, only those given
  SamplingOptions grid;                       // angles in radians once converted
  std::vector<double> theta_i_deg;
  double max_theta_deg = 60, hole_deg = 5, cluster_deg = 10;
  bool samples_given = false;
  double noise = 0, outliers = 0, outlier_size = 10, nonreciprocal = 0;
  bool cosine_mixup = false, with_sigma = false, json = false;
  // A spatially varying set (texel_set.h): `texels` texels, each sampled and
  // corrupted as one ordinary set with seed + kTexelSeedStride * t, and the
  // parameters in `vary` (name -> value at the last texel) interpolated
  // linearly from their value at texel 0.
  int texels = 0, width = 0;
  std::map<std::string, double> vary;
};

// Seed step between texels: each texel's three random streams (sampler,
// noise, outliers at seed, seed + 1, seed + 2) stay distinct.
constexpr std::uint64_t kTexelSeedStride = 1000003;

std::string Number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw hsh::Error("synth: " + what);
}

SamplingOptions MakeSamplingOptions(const SynthOptions& o, Sampling sampling) {
  SamplingOptions s = o.grid;
  if (!o.theta_i_deg.empty()) {
    std::vector<double> rad;
    for (double t : o.theta_i_deg) rad.push_back(t * kDegree);
    (sampling == Sampling::kFewIncidence ? s.few_theta_i : s.theta_i) = rad;
  }
  s.max_theta = o.max_theta_deg * kDegree;
  s.hole_radius = o.hole_deg * kDegree;
  s.cluster_radius = o.cluster_deg * kDegree;
  return s;
}

void CheckCorruptionOptions(const SynthOptions& o) {
  Require(std::isfinite(o.noise) && o.noise >= 0, "--noise must be >= 0 (got " + Number(o.noise) + ")");
  Require(o.outliers >= 0 && o.outliers <= 1,
          "--outliers must be a fraction in [0, 1] (got " + Number(o.outliers) + ")");
  Require(std::isfinite(o.outlier_size) && o.outlier_size >= 0,
          "--outlier-size must be >= 0 (got " + Number(o.outlier_size) + ")");
  Require(o.nonreciprocal >= 0 && o.nonreciprocal < 1,
          "--nonreciprocal must be in [0, 1) (got " + Number(o.nonreciprocal) + ")");
  if (o.with_sigma && !(o.noise > 0))
    throw CLI::ValidationError("--with-sigma", "needs --noise > 0 (sigma = noise * |f|)");
}

struct SynthSet {
  Measurements m;
  size_t n_outliers = 0;
  double scale = 0;  // of the non-reciprocal perturbation
};

// One set of samples of `brdf`, corrupted as the options say (the order of
// the steps is in the comment at the top).
SynthSet SynthOne(const SynthOptions& o, Sampling sampling, const SamplingOptions& so, const AnalyticBrdf& brdf) {
  SynthSet set;
  Measurements& m = set.m;
  m.x = Sample(sampling, so);
  Eigen::VectorXd v = brdf.Evaluate(m.x);
  if (o.nonreciprocal > 0) v = AddNonReciprocity(v, m.x, o.nonreciprocal, &set.scale);
  if (o.cosine_mixup) ApplyCosineMixup(&v, m.x);
  if (o.with_sigma) {
    const double floor = kSigmaFloor * v.cwiseAbs().maxCoeff();
    m.sigma = (o.noise * v.cwiseAbs().cwiseMax(floor)).eval();
  }
  if (o.noise > 0) AddRelativeNoise(&v, o.noise, so.seed + 1);
  if (o.outliers > 0) set.n_outliers = AddOutliers(&v, o.outliers, o.outlier_size, so.seed + 2).size();
  m.value = v;
  m.channels = {"value"};
  m.quantity = Quantity::kBrdf;

  std::ostringstream src;
  src << "hshfit synth: " << brdf.Describe() << "; sampling " << o.sampling;
  if (UsesCount(sampling)) src << " (" << m.size() << " pairs)";
  src << "; seed " << so.seed << "; noise " << Number(o.noise);
  if (o.outliers > 0) src << "; outliers " << set.n_outliers << " x" << Number(o.outlier_size);
  if (o.nonreciprocal > 0) src << "; nonreciprocal violation_l2 " << Number(o.nonreciprocal);
  if (o.cosine_mixup) src << "; cosine mix-up (values are f cos theta_o, labelled brdf)";
  src << "; command: " << CommandLine();
  m.source = src.str();
  return set;
}

// --texels T: T sets joined into a texel set, parameters varied linearly.
int RunSynthTexels(const SynthOptions& o, Sampling sampling, const SamplingOptions& so,
                   const BrdfParameters& parameters) {
  if (o.width < 0 || (o.width > 0 && o.texels % o.width != 0))
    throw CLI::ValidationError("--width", "must divide --texels (" + std::to_string(o.texels) + ")");
  const auto first = MakeAnalyticBrdf(o.model, parameters);
  const BrdfParameters start = first->parameters();  // with the defaults filled in
  for (const auto& [name, end] : o.vary)
    if (!start.count(name))
      throw CLI::ValidationError("--vary", "model " + o.model + " has no parameter '" + name + "'");
  std::vector<Measurements> parts;
  nlohmann::json varied = nlohmann::json::object();
  size_t outliers = 0;
  for (int t = 0; t < o.texels; ++t) {
    BrdfParameters p = parameters;
    const double x = o.texels > 1 ? static_cast<double>(t) / (o.texels - 1) : 0.0;
    for (const auto& [name, end] : o.vary) p[name] = start.at(name) + x * (end - start.at(name));
    SamplingOptions st = so;
    st.seed = so.seed + kTexelSeedStride * static_cast<std::uint64_t>(t);
    std::unique_ptr<AnalyticBrdf> brdf;
    try {
      brdf = MakeAnalyticBrdf(o.model, p);
    } catch (const hsh::Error& e) {
      throw hsh::Error("synth --vary: texel " + std::to_string(t) + ": " + e.what());
    }
    SynthSet set = SynthOne(o, sampling, st, *brdf);
    outliers += set.n_outliers;
    parts.push_back(std::move(set.m));
  }
  for (const auto& [name, end] : o.vary) varied[name] = {start.at(name), end};
  TexelLayout layout;
  Measurements m = JoinTexels(parts, &layout);
  layout.width = o.width;
  std::ostringstream src;
  src << "hshfit synth: " << o.texels << " texels of " << first->name() << ", varied " << varied.dump()
      << " linearly over the texels; each: " << parts[0].source;
  m.source = src.str();
  WriteTexelSet(o.output, m, layout);
  nlohmann::json j = {{"n_samples", m.size()},    {"n_texels", o.texels},  {"width", o.width},
                      {"model", first->name()},   {"parameters", start},   {"vary", varied},
                      {"sampling", o.sampling},   {"seed", so.seed},       {"noise", o.noise},
                      {"n_outliers", outliers},   {"channels", m.channels}, {"output", o.output}};
  Emit(o.json, j,
       "wrote " + std::to_string(o.texels) + " texels, " + std::to_string(m.size()) + " samples of " +
           first->name() + " (" + o.sampling + " sampling, noise " + Number(o.noise) + ") to " + o.output + "\n");
  return 0;
}

int RunSynth(const SynthOptions& o) {
  const Sampling sampling = SamplingFromString(o.sampling);
  if (o.samples_given && !UsesCount(sampling))
    throw CLI::ValidationError("--samples", "does not apply to --sampling " + o.sampling +
                                                " (its grid is sized by --theta-i-deg, "
                                                "--n-theta-o, --n-phi-o)");
  CheckCorruptionOptions(o);
  BrdfParameters parameters;
  for (const auto& [flag, v] : o.flag_values) parameters[kParameterFlags.at(flag)] = v;
  const SamplingOptions so = MakeSamplingOptions(o, sampling);
  if (UsesCount(sampling)) {
    // Per sample: the pair and its trigonometry, the values, sigma, noise
    // and the file's row-major copies, about 20 doubles.
    constexpr double kBytesPerSample = 160;
    const double n = static_cast<double>(so.count) * std::max(1, o.texels);
    CheckMemory(o.output, "synth of " + std::to_string(static_cast<long long>(n)) + " samples", n * kBytesPerSample);
  }
  if (o.texels > 0) return RunSynthTexels(o, sampling, so, parameters);
  if (!o.vary.empty() || o.width) throw CLI::ValidationError("--vary, --width", "need --texels");
  const auto brdf = MakeAnalyticBrdf(o.model, parameters);
  SynthSet set = SynthOne(o, sampling, so, *brdf);
  const Measurements& m = set.m;
  WriteMeasurements(o.output, m);

  nlohmann::json j = {{"n_samples", m.size()},
                      {"model", brdf->name()},
                      {"parameters", brdf->parameters()},
                      {"sampling", o.sampling},
                      {"seed", so.seed},
                      {"noise", o.noise},
                      {"n_outliers", set.n_outliers},
                      {"nonreciprocal", o.nonreciprocal},
                      {"nonreciprocal_scale", set.scale},
                      {"cosine_mixup", o.cosine_mixup},
                      {"sigma", o.with_sigma},
                      {"channels", m.channels},
                      {"output", o.output}};
  Emit(o.json, j,
       "wrote " + std::to_string(m.size()) + " samples of " + brdf->Describe() + " (" +
           o.sampling + " sampling, noise " + Number(o.noise) + ") to " + o.output + "\n");
  return 0;
}

}  // namespace

void RegisterSynth(CLI::App& app, Runner* run) {
  auto o = std::make_shared<SynthOptions>();
  auto* sub = app.add_subcommand("synth", "sample an analytic BRDF into a measurement file");
  sub->add_option("-o,--output", o->output, "output measurement file (HDF5)")->required();
  std::vector<std::string> models, samplings;
  for (auto m : AllBrdfModels()) models.push_back(ToString(m));
  for (auto s : AllSamplings()) samplings.push_back(ToString(s));
  sub->add_option("--model", o->model, "analytic BRDF")
      ->capture_default_str()
      ->check(CLI::IsMember(models));
  const char* help[][2] = {
      {"--rho-s", "specular albedo (cook-torrance*; default 0.3753)"},
      {"--rho-d", "diffuse albedo (cook-torrance*; default 1 - rho_s)"},
      {"--m", "Beckmann roughness (cook-torrance; default 0.3032)"},
      {"--n-ior", "refractive index (cook-torrance*; default 1.4433)"},
      {"--m-x", "roughness along the tangent at phi_a (cook-torrance-aniso; default 0.2)"},
      {"--m-y", "roughness across it (cook-torrance-aniso; default 0.4)"},
      {"--phi-a", "anisotropy orientation, radians (cook-torrance-aniso; default 0)"},
      {"--rho", "albedo (oren-nayar; default 1)"},
      {"--sigma", "roughness, radians (oren-nayar; default 0.5)"},
  };
  for (const auto& h : help) {
    const std::string flag = h[0];
    sub->add_option_function<double>(
        flag, [o, flag](const double& v) { o->flag_values[flag] = v; }, h[1]);
  }
  sub->add_option("--sampling", o->sampling, "direction-pair sampler")
      ->capture_default_str()
      ->check(CLI::IsMember(samplings));
  sub->add_option_function<int>(
         "--samples", [o](const int& n) { o->grid.count = n, o->samples_given = true; },
         "number of pairs (uniform, cosine, few-incidence, scattered; default 10000)")
      ->check(CLI::Range(1, 2000000000));
  sub->add_option("--seed", o->grid.seed, "random seed")->capture_default_str()->check(Unsigned());
  sub->add_option("--theta-i-deg", o->theta_i_deg,
                  "incidence angles in degrees (gonio, inplane, holed: default 0,15,...,75; "
                  "few-incidence: default 15,30,60)")
      ->delimiter(',');
  sub->add_option("--n-theta-o", o->grid.n_theta_o, "theta_o grid size (gonio, inplane, holed)")
      ->capture_default_str();
  sub->add_option("--n-phi-o", o->grid.n_phi_o, "phi_o grid size (gonio, holed)")->capture_default_str();
  sub->add_option("--max-theta-deg", o->max_theta_deg, "holed: drop theta_i or theta_o above this")
      ->capture_default_str();
  sub->add_option("--hole-deg", o->hole_deg, "holed: beam-hole radius around u_o = u_i")
      ->capture_default_str();
  sub->add_option("--clusters", o->grid.n_clusters, "scattered: number of clusters")->capture_default_str();
  sub->add_option("--cluster-deg", o->cluster_deg, "scattered: cluster angular std, degrees")
      ->capture_default_str();
  sub->add_option("--noise", o->noise, "relative Gaussian noise sigma_rel")->capture_default_str()->check(FiniteIn(0, 1e6));
  sub->add_flag("--with-sigma", o->with_sigma, "write /samples/sigma = noise * |f| (needs --noise > 0)");
  sub->add_option("--outliers", o->outliers, "fraction of samples made outliers")->capture_default_str()->check(FiniteIn(0, 1));
  sub->add_option("--outlier-size", o->outlier_size, "outliers are multiplied by this factor")
      ->capture_default_str();
  sub->add_option("--nonreciprocal", o->nonreciprocal,
                  "inject a non-reciprocal part with violation_l2 = EPS over the samples")
      ->capture_default_str();
  sub->add_flag("--cosine-mixup", o->cosine_mixup, "store f cos theta_o but label it brdf");
  sub->add_option("--texels", o->texels,
                  "write a spatially varying set of this many texels, each sampled like one set "
                  "(docs/TEXELS.md)")
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--width", o->width, "--texels: texels per image row (0: not an image)")->capture_default_str();
  sub->add_option_function<std::vector<std::string>>(
         "--vary",
         [o](const std::vector<std::string>& items) {
           for (const auto& item : items) {
             const auto eq = item.find('=');
             if (eq == std::string::npos || eq == 0)
               throw CLI::ValidationError("--vary", "expected NAME=VALUE (e.g. m=0.5), got '" + item + "'");
             try {
               o->vary[item.substr(0, eq)] = std::stod(item.substr(eq + 1));
             } catch (const std::exception&) {
               throw CLI::ValidationError("--vary", "not a number in '" + item + "'");
             }
           }
         },
         "--texels: parameter NAME (as in analytic_brdf.h: m, rho_d, sigma, ...) goes linearly from its "
         "value at texel 0 to VALUE at the last texel")
      ->delimiter(',');
  AddJsonFlag(sub, &o->json);
  sub->callback([o, run] { *run = [o] { return RunSynth(*o); }; });
}

}  // namespace hshfit::cli
