#include "hshfit/texel_models.h"

#include <cmath>
#include <limits>

#include "internal/hdf5_util.h"
#include "hsh/error.h"
#include "internal/model_datasets.h"

namespace hshfit {
namespace {

constexpr const char* kFormat = "hsh-texel-models";
constexpr int kFormatVersion = 1;
using IntMatrix = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>;

// A 1-D dataset of `n` entries (or 2-D [n, cols] when cols > 0), read whole.
Eigen::MatrixXd ReadShaped(const h5::File& f, const std::string& name, Eigen::Index n, Eigen::Index cols) {
  const std::vector<hsize_t> shape = f.Shape(name);
  const bool ok = cols == 0 ? shape.size() == 1 && static_cast<Eigen::Index>(shape[0]) == n
                            : shape.size() == 2 && static_cast<Eigen::Index>(shape[0]) == n &&
                                  static_cast<Eigen::Index>(shape[1]) == cols;
  if (!ok)
    f.Fail(name, cols == 0 ? "expected shape [T] with T = " + std::to_string(n)
                           : "expected shape [T, " + std::to_string(cols) + "] with T = " + std::to_string(n));
  return f.ReadDoubles(name);
}

Eigen::VectorXi ReadFlags(const h5::File& f, const std::string& name, Eigen::Index n) {
  const std::vector<hsize_t> shape = f.Shape(name);
  if (shape.size() != 1 || static_cast<Eigen::Index>(shape[0]) != n)
    f.Fail(name, "expected shape [T] with T = " + std::to_string(n));
  return f.ReadIntegers(name).col(0);
}

}  // namespace

Model TexelModels::Texel(Eigen::Index t) const {
  if (t < 0 || t >= n_texels())
    throw hsh::Error("texel " + std::to_string(t + first_texel) + " is out of range [" +
                     std::to_string(first_texel) + ", " + std::to_string(first_texel + n_texels()) + ")");
  if (!ok[t]) throw hsh::Error("texel " + std::to_string(t + first_texel) + " was not fitted");
  Model m = model;
  const Eigen::Index k = m.n_coefficients(), c = static_cast<Eigen::Index>(m.channels.size());
  m.coefficients.resize(k, c);
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index ch = 0; ch < c; ++ch) m.coefficients(j, ch) = coefficients(t, j * c + ch);
  m.lambda = lambda[t];
  m.numbers["n_samples"] = n_samples[t];
  m.numbers["texel"] = static_cast<double>(t + first_texel);
  return m;
}

TexelModels JoinTexelModels(const std::vector<TexelModels>& slices) {
  HSH_CHECK(!slices.empty(), "JoinTexelModels needs at least one slice");
  TexelModels all;
  all.first_texel = slices.front().first_texel;
  all.width = slices.front().width;
  Eigen::Index texels = 0, cols = 0, channels = 0;
  for (const TexelModels& s : slices) {
    if (s.first_texel != all.first_texel + texels)
      throw hsh::Error("texel slices do not join: slice starting at texel " + std::to_string(s.first_texel) +
                       " follows texel " + std::to_string(all.first_texel + texels - 1));
    if (s.model.n_coefficients() > 0) {
      if (all.model.n_coefficients() == 0) {
        all.model = s.model;
      } else if (s.model.index != all.model.index || s.model.family != all.model.family ||
                 s.model.channels != all.model.channels) {
        throw hsh::Error("texel " + std::to_string(s.first_texel) +
                         ": its model's basis or channels differ from the other texels'");
      }
    }
    texels += s.n_texels();
    cols = std::max(cols, s.coefficients.cols());
    channels = std::max(channels, s.train_rms.cols());
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  all.coefficients = Eigen::MatrixXd::Constant(texels, cols, nan);
  all.train_rms = Eigen::MatrixXd::Constant(texels, channels, nan);
  all.train_rel_rms = all.train_rms;
  all.ok.resize(texels);
  all.n_samples.resize(texels);
  all.lambda.resize(texels);
  all.min_value.resize(texels);
  all.albedo_max.resize(texels);
  all.far_fraction.resize(texels);
  Eigen::Index row = 0;
  for (const TexelModels& s : slices) {
    const Eigen::Index n = s.n_texels();
    for (Eigen::Index t = 0; t < n; ++t)
      if (s.ok[t]) {
        if (s.coefficients.cols() != cols || s.train_rms.cols() != channels)
          throw hsh::Error("texel " + std::to_string(s.first_texel + t) + ": coefficient shape differs");
        all.coefficients.row(row + t) = s.coefficients.row(t);
        all.train_rms.row(row + t) = s.train_rms.row(t);
        all.train_rel_rms.row(row + t) = s.train_rel_rms.row(t);
      }
    all.ok.segment(row, n) = s.ok;
    all.n_samples.segment(row, n) = s.n_samples;
    all.lambda.segment(row, n) = s.lambda;
    all.min_value.segment(row, n) = s.min_value;
    all.albedo_max.segment(row, n) = s.albedo_max;
    all.far_fraction.segment(row, n) = s.far_fraction;
    all.errors.insert(all.errors.end(), s.errors.begin(), s.errors.end());
    row += n;
  }
  return all;
}

void WriteTexelModels(const std::string& path, const TexelModels& t) {
  auto fail = [&](const std::string& what) { throw hsh::Error(path + ": " + what); };
  const Eigen::Index n = t.n_texels(), k = t.model.n_coefficients(),
                     c = static_cast<Eigen::Index>(t.model.channels.size());
  if (t.first_texel != 0 || n == 0) fail("texel models must cover the whole set, from texel 0");
  if (k == 0) fail("no texel was fitted: nothing to write");
  if (t.coefficients.rows() != n || t.coefficients.cols() != k * c || t.n_samples.size() != n ||
      t.lambda.size() != n || t.train_rms.rows() != n || t.train_rms.cols() != c ||
      t.train_rel_rms.rows() != n || t.train_rel_rms.cols() != c || t.min_value.size() != n ||
      t.albedo_max.size() != n || t.far_fraction.size() != n)
    fail("per-texel arrays must have T = " + std::to_string(n) + " rows (coefficients K C = " +
         std::to_string(k * c) + " columns)");
  CheckModelAttributes(path, t.model);
  h5::WriteAtomically(path, [&](h5::File& f) {
    WriteModelAttributes(f, t.model, kFormat, kFormatVersion);
    f.CreateGroup("/texels");
    f.WriteInteger("/texels", "width", t.width);
    f.WriteDoubles("/texels/coefficients", t.coefficients, 2);
    f.WriteIntegers("/texels/ok", t.ok, 1);
    f.WriteIntegers("/texels/n_samples", t.n_samples, 1);
    f.WriteDoubles("/texels/lambda", t.lambda, 1);
    f.WriteDoubles("/texels/train_rms", t.train_rms, 2);
    f.WriteDoubles("/texels/train_rel_rms", t.train_rel_rms, 2);
    f.WriteDoubles("/texels/min_value", t.min_value, 1);
    f.WriteDoubles("/texels/albedo_max", t.albedo_max, 1);
    f.WriteDoubles("/texels/far_fraction", t.far_fraction, 1);
  });
}

TexelModels ReadTexelModels(const std::string& path) {
  const h5::File f = h5::File::OpenRead(path);
  h5::CheckFormat(f, kFormat, kFormatVersion);
  TexelModels t;
  ReadModelAttributes(f, &t.model);
  ReadModelIndex(f, &t.model);
  CheckModelIndex(f, t.model);
  const Eigen::Index k = t.model.n_coefficients(), c = static_cast<Eigen::Index>(t.model.channels.size());
  if (c == 0) f.Fail("attribute channels", "no channels");
  const std::vector<hsize_t> shape = f.Shape("/texels/coefficients");
  if (shape.size() != 2 || shape[0] == 0)
    f.Fail("/texels/coefficients", "expected a 2-D dataset [T, K C] with T > 0");
  const Eigen::Index n = static_cast<Eigen::Index>(shape[0]);
  t.coefficients = ReadShaped(f, "/texels/coefficients", n, k * c);
  t.ok = ReadFlags(f, "/texels/ok", n);
  t.n_samples = ReadFlags(f, "/texels/n_samples", n);
  t.lambda = ReadShaped(f, "/texels/lambda", n, 0).col(0);
  t.train_rms = ReadShaped(f, "/texels/train_rms", n, c);
  t.train_rel_rms = ReadShaped(f, "/texels/train_rel_rms", n, c);
  // The physical checks are optional (NaN when absent).
  Eigen::VectorXd* checks[] = {&t.min_value, &t.albedo_max, &t.far_fraction};
  const char* check_names[] = {"/texels/min_value", "/texels/albedo_max", "/texels/far_fraction"};
  for (int k = 0; k < 3; ++k)
    *checks[k] = f.HasObject(check_names[k]) ? Eigen::VectorXd(ReadShaped(f, check_names[k], n, 0).col(0))
                                              : Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  if (f.HasAttribute("/texels", "width")) t.width = static_cast<int>(f.ReadInteger("/texels", "width"));
  for (Eigen::Index r = 0; r < n; ++r) {
    if (t.ok[r] != 0 && t.ok[r] != 1) f.Fail("/texels/ok", "entry " + std::to_string(r) + " is not 0 or 1");
    if (t.ok[r] && !t.coefficients.row(r).allFinite())
      f.Fail("/texels/coefficients", "row " + std::to_string(r) + " (a fitted texel) contains NaN or inf");
    if (t.n_samples[r] < 0) f.Fail("/texels/n_samples", "entry " + std::to_string(r) + " is negative");
  }
  t.errors.assign(static_cast<size_t>(n), "");
  return t;
}

}  // namespace hshfit
