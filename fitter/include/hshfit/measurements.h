// A set of BRDF measurements: S direction pairs, C channels of values, and
// optional 1-sigma uncertainties (CONVENTIONS.md section 6).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hsh/direction.h"

namespace hshfit {

// What /samples/value holds: the BRDF f (sr^-1) or f cos theta_o.
enum class Quantity { kBrdf, kBrdfCos };
std::string ToString(Quantity q);         // "brdf" | "brdf_cos"
Quantity QuantityFromString(const std::string& name);  // throws hsh::Error

struct Measurements {
  hsh::DirectionPairs x;              // radians, CONVENTIONS 1
  Eigen::MatrixXd value;              // S x C
  std::vector<std::string> channels;  // C names, e.g. "532nm", "R"
  Eigen::MatrixXd sigma;              // empty, S x 1 or S x C (1-sigma)
  Quantity quantity = Quantity::kBrdf;
  std::string source;                 // free text (provenance)

  Eigen::Index size() const { return x.size(); }
  int n_channels() const { return static_cast<int>(value.cols()); }
  // Index of a channel by name; throws hsh::Error listing the names.
  int ChannelIndex(const std::string& name) const;
  // The same measurements restricted to one channel.
  Measurements Channel(int c) const;
  // Rows by index list (for folds and subsets).
  Measurements Rows(const std::vector<Eigen::Index>& rows) const;
  // Sigma of sample s in channel c (0 when absent).
  double Sigma(Eigen::Index s, int c) const;
  // BRDF values whatever `quantity` is: value / cos theta_o for brdf_cos.
  Eigen::MatrixXd BrdfValues() const;
  // Checks the invariants (sizes agree, finite values, theta in range,
  // channel names unique and as many as columns, sigma > 0); throws
  // hsh::Error naming `where` (a file name) and the first bad row, counted
  // from `first_row` (for a row range read from a larger file).
  void Validate(const std::string& where, Eigen::Index first_row = 0) const;
};

// Checks direction pairs as Measurements::Validate does (equal lengths,
// finite angles, theta in [0, pi/2] radians); throws hsh::Error naming
// `where` and the first bad row. For library entry points taking bare pairs.
void ValidateDirections(const hsh::DirectionPairs& x, const std::string& where, Eigen::Index first_row = 0);
// The same and the values: S > 0 pairs, `value` S x C (C > 0) and finite,
// `sigma` empty, S x 1 or S x C, finite and > 0. `channels` (C names), when
// given, names the channel of a bad value.
void ValidateSamples(const hsh::DirectionPairs& x, const Eigen::MatrixXd& value, const Eigen::MatrixXd& sigma,
                     const std::string& where, Eigen::Index first_row = 0,
                     const std::vector<std::string>* channels = nullptr);

}  // namespace hshfit
