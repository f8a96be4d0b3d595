// csv-grid export (model_export.h): f on a regular angle grid.
#include <string>
#include <vector>

#include "hsh/error.h"
#include "hsh/family.h"
#include "hshfit/csv_table.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"

namespace hshfit {

long long WriteCsvGrid(const Model& model, const std::string& path, int n_theta, int n_phi) {
  if (n_theta < 1 || n_phi < 1)
    throw hsh::Error(path + ": csv-grid needs n_theta >= 1 and n_phi >= 1 (got " + std::to_string(n_theta) +
                     ", " + std::to_string(n_phi) + ")");
  const long long n_phi_i = hsh::IsIsotropic(model.family) ? 1 : n_phi;
  const long long rows = n_phi_i * (n_theta + 1LL) * (n_theta + 1LL) * n_phi;
  if (rows > 50000000LL) throw hsh::Error(path + ": csv-grid of " + std::to_string(rows) + " rows is too large");
  hsh::DirectionPairs x(static_cast<Eigen::Index>(rows));
  Eigen::Index r = 0;
  for (long long a = 0; a < n_phi_i; ++a)
    for (int ti = 0; ti <= n_theta; ++ti)
      for (int to = 0; to <= n_theta; ++to)
        for (int b = 0; b < n_phi; ++b, ++r)
          x.set(r, {ti * (hsh::kPi / 2) / n_theta, static_cast<double>(a) * 2 * hsh::kPi / n_phi},
                {to * (hsh::kPi / 2) / n_theta, b * 2 * hsh::kPi / n_phi});
  const Eigen::MatrixXd f = PredictBrdf(model, x);
  std::vector<std::string> header = {"theta_i", "phi_i", "theta_o", "phi_o"};
  for (const auto& c : model.channels) header.push_back(c);
  Eigen::MatrixXd table(x.size(), 4 + f.cols());
  table << x.theta_i, x.phi_i, x.theta_o, x.phi_o, f;
  WriteCsvTable(path, header, table);
  return rows * f.cols();
}

}  // namespace hshfit
