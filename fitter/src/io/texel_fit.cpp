#include "hshfit/texel_fit.h"

#include <limits>
#include <numeric>

#include "hsh/error.h"
#include "hshfit/measurement_file.h"

namespace hshfit {

TexelModels FitTexels(const std::string& path, const TexelLayout& layout, Eigen::Index begin, Eigen::Index end,
                      const FitOptions& options, const std::string& channel) {
  if (!(begin >= 0 && begin <= end && end <= layout.n_texels()))
    throw hsh::Error("FitTexels: texel range [" + std::to_string(begin) + ", " + std::to_string(end) +
                     ") is not inside [0, " + std::to_string(layout.n_texels()) + "] of " + path);
  // Invalid options would fail every texel alike: one error instead.
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("FitTexels: fit options: " + why);
  TexelModels out;
  out.first_texel = begin;
  out.width = layout.width;
  const Eigen::Index n = end - begin;
  out.ok = Eigen::VectorXi::Zero(n);
  out.n_samples.resize(n);
  out.lambda = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  out.min_value = out.albedo_max = out.far_fraction = out.lambda;
  out.errors.assign(static_cast<size_t>(n), "");
  if (n == 0) return out;

  // All rows of the range in one read; texel t's are a contiguous block.
  const Eigen::Index first_row = layout.begin(begin), last_row = layout.end(end - 1);
  Measurements rows;
  if (last_row > first_row) {
    rows = ReadMeasurements(path, first_row, last_row);
    if (!channel.empty()) rows = rows.Channel(rows.ChannelIndex(channel));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index t = begin + j, a = layout.begin(t), b = layout.end(t);
    out.n_samples[j] = static_cast<int>(b - a);
    const std::string where =
        path + ": texel " + std::to_string(t) + " (rows " + std::to_string(a) + ".." + std::to_string(b) + ")";
    if (b == a) {
      out.errors[static_cast<size_t>(j)] = where + ": no samples";
      continue;
    }
    std::vector<Eigen::Index> mine(static_cast<size_t>(b - a));
    std::iota(mine.begin(), mine.end(), a - first_row);
    const FitReport r = TryFit(rows.Rows(mine), options);
    if (r.status == FitStatus::kFailed) {
      out.errors[static_cast<size_t>(j)] = where + ": " + r.message;
      continue;
    }
    const Eigen::Index k = r.model.n_coefficients(), c = r.model.n_channels();
    if (out.model.n_coefficients() == 0) {
      out.model = r.model;
      out.model.coefficients.resize(0, 0);
      out.model.covariance.resize(0, 0);
      out.model.sigma2.resize(0);
      out.model.noise.resize(0, 0);
      out.model.se_inflation.resize(0);  // per texel, like the coefficients: not kept (no intervals for texels)
      out.model.numbers.clear();
      out.model.strings.clear();
      out.model.lambda = options.lambda;
      out.coefficients = Eigen::MatrixXd::Constant(n, k * c, nan);
      out.train_rms = Eigen::MatrixXd::Constant(n, c, nan);
      out.train_rel_rms = out.train_rms;
    } else if (r.model.index != out.model.index) {
      out.errors[static_cast<size_t>(j)] = where + ": its model's functions differ from the first texel's";
      continue;
    }
    for (Eigen::Index q = 0; q < k; ++q)
      for (Eigen::Index ch = 0; ch < c; ++ch) out.coefficients(j, q * c + ch) = r.model.coefficients(q, ch);
    for (Eigen::Index ch = 0; ch < c; ++ch) {
      out.train_rms(j, ch) = r.channels[static_cast<size_t>(ch)].train.rms;
      out.train_rel_rms(j, ch) = r.channels[static_cast<size_t>(ch)].train.rel_rms;
    }
    out.lambda[j] = r.lambda;
    if (r.physics_checked) {
      out.min_value[j] = r.physics.min_value;
      out.albedo_max[j] = r.physics.albedo_max;
      out.far_fraction[j] = r.physics.far_fraction;
    }
    out.ok[j] = 1;
  }
  return out;
}

}  // namespace hshfit
