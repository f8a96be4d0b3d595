// The basis families a user can name, with their string names (shared by CLI
// flags and the model file's `basis` attribute, CONVENTIONS 6-7).
#pragma once

#include <string>
#include <vector>

namespace hsh {

enum class Family {
  kHelmholtzHsh,   // "helmholtz-hsh": anisotropic reciprocal HSH, eqs. 7-8
  kIsotropicHsh,   // "isotropic-hsh": isotropic reciprocal HSH subspace
  kZernikeIso,     // "zernike-iso": Koenderink-van Doorn isotropic Zernike
  kZernikeAniso,   // "zernike-aniso": Koenderink-van Doorn anisotropic Zernike
  kHalfDiffHsh,    // "halfdiff-hsh": isotropic HSH in half/difference coordinates
  kHalfDiffHshAniso,  // "halfdiff-hsh-aniso": full HSH products in half/difference coordinates
};

// Which part of the full tensor-product space a basis spans.
enum class Part {
  kReciprocal,   // f(u_i, u_o) = f(u_o, u_i) for every function
  kComplement,   // the non-reciprocal complement: f(u_i, u_o) = -f(u_o, u_i)
};

std::string ToString(Family family);
// Throws hsh::Error listing the valid names when `name` is not one.
Family FamilyFromString(const std::string& name);
std::vector<Family> AllFamilies();
bool IsIsotropic(Family family);
// Whether the family is built on half/difference angles (halfdiff-hsh,
// halfdiff-hsh-aniso), and so takes a theta_h warp (basis.h).
bool IsHalfDiff(Family family);

std::string ToString(Part part);
Part PartFromString(const std::string& name);

}  // namespace hsh
