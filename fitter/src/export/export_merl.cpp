// The MERL table of a model (model_export.h, CONVENTIONS 8): f at every
// cell's start angles, merl.h's cell order and angles (MerlCellAngles).
#include <algorithm>
#include <vector>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "hshfit/merl.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"

namespace hshfit {

std::vector<double> MerlTable(const Model& model, long long* n_clamped, long long* n_below_horizon) {
  const int C = model.n_channels();
  if (C != 1 && C != 3)
    throw hsh::Error("MERL export needs a model with 1 channel (written to R, G and B) or 3 (R, G, B), this one has " +
                     std::to_string(C));
  // Cells whose start angles map to two directions above the horizon.
  std::vector<int> cells;
  std::vector<hsh::Direction> in, out;
  cells.reserve(kMerlCells);
  for (int cell = 0; cell < kMerlCells; ++cell) {
    hsh::Direction a, b;
    if (!hsh::FromHalfDiff(MerlCellAngles(cell, 0.0), &a, &b)) continue;
    cells.push_back(cell);
    in.push_back(a);
    out.push_back(b);
  }
  hsh::DirectionPairs x(static_cast<Eigen::Index>(cells.size()));
  for (size_t s = 0; s < cells.size(); ++s) x.set(static_cast<Eigen::Index>(s), in[s], out[s]);
  const Eigen::MatrixXd f = PredictBrdf(model, x);

  std::vector<double> table(3 * static_cast<size_t>(kMerlCells), 0.0);
  long long clamped = 0;
  for (size_t s = 0; s < cells.size(); ++s) {
    for (int c = 0; c < 3; ++c) {
      double v = f(static_cast<Eigen::Index>(s), C == 1 ? 0 : c);
      if (v < 0) {
        v = 0;
        ++clamped;
      }
      table[static_cast<size_t>(c) * kMerlCells + cells[s]] = v;
    }
  }
  if (n_clamped) *n_clamped = clamped;
  if (n_below_horizon) *n_below_horizon = kMerlCells - static_cast<long long>(cells.size());
  return table;
}

}  // namespace hshfit
