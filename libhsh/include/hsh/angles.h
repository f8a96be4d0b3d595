// Angle units: radians throughout (CONVENTIONS 2); degrees only at the
// edges (file formats, CLI options, messages), converted with kDegree.
#pragma once

#include "hsh/direction.h"

namespace hsh {

constexpr double kDegree = kPi / 180;  // one degree in radians

}  // namespace hsh
