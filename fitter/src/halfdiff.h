// Private: Rusinkiewicz half/difference coordinates (CONVENTIONS.md
// section 3), for the MERL and ALTA readers. h = normalised(u_i + u_o) with
// polar angle theta_h and azimuth phi_h; d = u_i in the frame where h is the
// pole (rotate by -phi_h about z, then by -theta_h about y), polar theta_d,
// azimuth phi_d. A public version is planned; until then this one is
// internal to the fitter.
#pragma once

#include "hsh/direction.h"

namespace hshfit::internal {

struct HalfDiff {
  double theta_h = 0, phi_h = 0, theta_d = 0, phi_d = 0;
};

// (u_i, u_o) -> half/difference angles; phi_h and phi_d in [0, 2 pi).
HalfDiff ToHalfDiff(const hsh::Direction& in, const hsh::Direction& out);

// Half/difference angles -> (u_i, u_o). Returns false (leaving the outputs
// set) when either direction lies below the horizon by more than
// hsh::kThetaTolerance; polar angles are clamped into [0, pi/2].
bool FromHalfDiff(const HalfDiff& hd, hsh::Direction* in, hsh::Direction* out);

}  // namespace hshfit::internal
