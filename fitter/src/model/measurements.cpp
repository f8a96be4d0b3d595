#include "hshfit/measurements.h"

#include <cmath>
#include <set>
#include <sstream>

#include "hsh/error.h"

namespace hshfit {

std::string ToString(Quantity q) { return q == Quantity::kBrdf ? "brdf" : "brdf_cos"; }

Quantity QuantityFromString(const std::string& name) {
  if (name == "brdf") return Quantity::kBrdf;
  if (name == "brdf_cos") return Quantity::kBrdfCos;
  throw hsh::Error("unknown quantity '" + name + "' (valid: brdf, brdf_cos)");
}

int Measurements::ChannelIndex(const std::string& name) const {
  std::string all;
  for (size_t c = 0; c < channels.size(); ++c) {
    if (channels[c] == name) return static_cast<int>(c);
    all += (c ? ", " : "") + channels[c];
  }
  throw hsh::Error("no channel '" + name + "' (channels: " + all + ")");
}

Measurements Measurements::Channel(int c) const {
  HSH_CHECK(c >= 0 && c < n_channels(), "channel out of range");
  Measurements r;
  r.x = x;
  r.value = value.col(c);
  r.channels = {channels[c]};
  if (sigma.size()) r.sigma = sigma.cols() == 1 ? sigma : Eigen::MatrixXd(sigma.col(c));
  r.quantity = quantity;
  r.source = source;
  return r;
}

Measurements Measurements::Rows(const std::vector<Eigen::Index>& rows) const {
  Measurements r;
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  r.x.resize(n);
  r.value.resize(n, value.cols());
  if (sigma.size()) r.sigma.resize(n, sigma.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index s = rows[k];
    HSH_CHECK(s >= 0 && s < size(), "row out of range");
    r.x.set(k, x.in(s), x.out(s));
    r.value.row(k) = value.row(s);
    if (sigma.size()) r.sigma.row(k) = sigma.row(s);
  }
  r.channels = channels;
  r.quantity = quantity;
  r.source = source;
  return r;
}

double Measurements::Sigma(Eigen::Index s, int c) const {
  if (sigma.size() == 0) return 0.0;
  return sigma.cols() == 1 ? sigma(s, 0) : sigma(s, c);
}

Eigen::MatrixXd Measurements::BrdfValues() const {
  if (quantity == Quantity::kBrdf) return value;
  Eigen::MatrixXd f = value;
  for (Eigen::Index s = 0; s < size(); ++s) f.row(s) /= std::cos(x.theta_o[s]);
  return f;
}

void ValidateDirections(const hsh::DirectionPairs& x, const std::string& where, Eigen::Index first_row) {
  auto fail = [&](const std::string& what) { throw hsh::Error(where + ": " + what); };
  const Eigen::Index n = x.size();
  if (x.phi_i.size() != n || x.theta_o.size() != n || x.phi_o.size() != n)
    fail("theta_i, phi_i, theta_o, phi_o have different lengths");
  const double tmax = hsh::kPi / 2 + hsh::kThetaTolerance;
  for (Eigen::Index s = 0; s < n; ++s) {
    const double a[4] = {x.theta_i[s], x.phi_i[s], x.theta_o[s], x.phi_o[s]};
    const char* names[4] = {"theta_i", "phi_i", "theta_o", "phi_o"};
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(a[k])) fail("row " + std::to_string(first_row + s) + ": " + names[k] + " is not finite");
    }
    for (int k : {0, 2}) {
      if (a[k] < -hsh::kThetaTolerance || a[k] > tmax) {
        std::ostringstream os;
        os << "row " << first_row + s << ": " << names[k] << " = " << a[k]
           << " rad is outside [0, pi/2] (angles must be in radians)";
        fail(os.str());
      }
    }
  }
}

void ValidateSamples(const hsh::DirectionPairs& x, const Eigen::MatrixXd& value, const Eigen::MatrixXd& sigma,
                     const std::string& where, Eigen::Index first_row, const std::vector<std::string>* channels) {
  auto fail = [&](const std::string& what) { throw hsh::Error(where + ": " + what); };
  const Eigen::Index n = x.size();
  if (n == 0) fail("no samples");
  ValidateDirections(x, where, first_row);
  if (value.rows() != n)
    fail("value has " + std::to_string(value.rows()) + " rows but there are " +
         std::to_string(n) + " direction pairs");
  if (value.cols() == 0) fail("no value channels");
  if (sigma.size() && (sigma.rows() != n || (sigma.cols() != 1 && sigma.cols() != value.cols())))
    fail("sigma must be [S] or [S, C] with S = " + std::to_string(n));
  for (Eigen::Index s = 0; s < n; ++s) {
    for (Eigen::Index c = 0; c < value.cols(); ++c) {
      if (!std::isfinite(value(s, c)))
        fail("row " + std::to_string(first_row + s) + ", channel " +
             (channels ? (*channels)[c] : std::to_string(c)) + ": value is not finite");
    }
    for (Eigen::Index c = 0; c < sigma.cols(); ++c) {
      if (!std::isfinite(sigma(s, c)) || sigma(s, c) <= 0)
        fail("row " + std::to_string(first_row + s) + ": sigma must be finite and > 0");
    }
  }
}

void Measurements::Validate(const std::string& where, Eigen::Index first_row) const {
  auto fail = [&](const std::string& what) { throw hsh::Error(where + ": " + what); };
  if (x.size() > 0 && value.cols() > 0 && static_cast<Eigen::Index>(channels.size()) != value.cols())
    fail(std::to_string(channels.size()) + " channel names for " + std::to_string(value.cols()) +
         " value columns");
  std::set<std::string> unique(channels.begin(), channels.end());
  if (unique.size() != channels.size()) fail("channel names are not unique");
  ValidateSamples(x, value, sigma, where, first_row, &channels);
}

}  // namespace hshfit
