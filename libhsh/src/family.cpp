#include "hsh/family.h"

#include "hsh/error.h"

namespace hsh {
namespace {
struct FamilyName {
  Family family;
  const char* name;
};
constexpr FamilyName kFamilies[] = {
    {Family::kHelmholtzHsh, "helmholtz-hsh"},
    {Family::kIsotropicHsh, "isotropic-hsh"},
    {Family::kZernikeIso, "zernike-iso"},
    {Family::kZernikeAniso, "zernike-aniso"},
    {Family::kHalfDiffHsh, "halfdiff-hsh"},
    {Family::kHalfDiffHshAniso, "halfdiff-hsh-aniso"},
};
}  // namespace

std::string ToString(Family family) {
  for (const auto& f : kFamilies)
    if (f.family == family) return f.name;
  throw PreconditionError("unknown basis family");
}

Family FamilyFromString(const std::string& name) {
  std::string valid;
  for (const auto& f : kFamilies) {
    if (name == f.name) return f.family;
    valid += (valid.empty() ? "" : ", ") + std::string(f.name);
  }
  throw Error("unknown basis family '" + name + "' (valid: " + valid + ")");
}

std::vector<Family> AllFamilies() {
  std::vector<Family> all;
  for (const auto& f : kFamilies) all.push_back(f.family);
  return all;
}

bool IsIsotropic(Family family) {
  return family == Family::kIsotropicHsh || family == Family::kZernikeIso ||
         family == Family::kHalfDiffHsh;
}

bool IsHalfDiff(Family family) { return family == Family::kHalfDiffHsh || family == Family::kHalfDiffHshAniso; }

std::string ToString(Part part) { return part == Part::kReciprocal ? "reciprocal" : "complement"; }

Part PartFromString(const std::string& name) {
  if (name == "reciprocal") return Part::kReciprocal;
  if (name == "complement") return Part::kComplement;
  throw Error("unknown basis part '" + name + "' (valid: reciprocal, complement)");
}

}  // namespace hsh
