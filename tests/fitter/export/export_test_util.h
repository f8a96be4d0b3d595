// Shared helpers of the export tests: models with chosen coefficients.
#pragma once

#include <random>
#include <string>

#include "hsh/basis.h"
#include "hshfit/model.h"

namespace hshfit::testing {

// Every function of `family` at `order` with coefficients 1 / (1 + j) times
// a random sign, offset per channel, so that channels differ.
inline Model ChosenModel(hsh::Family family, int order, int channels, std::uint64_t seed,
                         Target target = Target::kBrdf) {
  Model m;
  m.family = family;
  m.order = order;
  m.target = target;
  m.index = hsh::MakeBasis(family, order)->index();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  m.coefficients.resize(m.n_coefficients(), channels);
  for (int j = 0; j < m.n_coefficients(); ++j)
    for (int c = 0; c < channels; ++c) m.coefficients(j, c) = u(rng) / (1.0 + j);
  // A positive mean level, so most values are > 0.
  for (int c = 0; c < channels; ++c) m.coefficients(0, c) = 2.0 + c;
  for (int c = 0; c < channels; ++c) m.channels.push_back(channels == 3 ? std::string(1, "RGB"[c]) : "ch" + std::to_string(c));
  m.solver = "chosen";
  return m;
}

}  // namespace hshfit::testing
