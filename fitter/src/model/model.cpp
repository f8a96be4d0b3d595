#include "hshfit/model.h"

#include <set>
#include <tuple>

#include "hsh/error.h"
#include "hsh/halfdiff.h"

namespace hshfit {

std::string ToString(Target t) {
  switch (t) {
    case Target::kBrdf:
      return "brdf";
    case Target::kBrdfCosCos:
      return "brdf-coscos";
    case Target::kBrdfCosCosSoft:
      return "brdf-coscos-soft";
  }
  return "?";
}

Target TargetFromString(const std::string& name) {
  if (name == "brdf") return Target::kBrdf;
  if (name == "brdf-coscos") return Target::kBrdfCosCos;
  if (name == "brdf-coscos-soft") return Target::kBrdfCosCosSoft;
  throw hsh::Error("unknown target '" + name + "' (valid: brdf, brdf-coscos, brdf-coscos-soft)");
}

std::string ToString(Link l) { return l == Link::kIdentity ? "identity" : "log"; }

Link LinkFromString(const std::string& name) {
  if (name == "identity") return Link::kIdentity;
  if (name == "log") return Link::kLog;
  throw hsh::Error("unknown link '" + name + "' (valid: identity, log)");
}

std::string ThetaHWarpProblem(hsh::Family family, double gamma) {
  if (!hsh::ValidThetaHWarp(gamma)) return "theta_h warp " + std::to_string(gamma) + " out of range (0, 1]";
  if (gamma != 1.0 && !hsh::IsHalfDiff(family))
    return "theta_h warp " + std::to_string(gamma) + " needs a half/difference basis (halfdiff-hsh, "
           "halfdiff-hsh-aniso), not " + hsh::ToString(family);
  return "";
}

std::string DegreeCapsProblem(hsh::Family family, int order, hsh::DegreeCaps caps) {
  (void)order;  // caps above the order remove nothing (hsh::NormalizedCaps)
  for (const int c : {caps.theta_d, caps.phi_d})
    if (c < -1) return "degree cap " + std::to_string(c) + " out of range (-1: none, else >= 0)";
  if (caps.any() && !hsh::IsHalfDiff(family))
    return "degree caps (theta_d order, phi_d order) need a half/difference basis (halfdiff-hsh, "
           "halfdiff-hsh-aniso), not " + hsh::ToString(family);
  return "";
}

std::unique_ptr<hsh::Basis> Model::MakeBasis() const {
  if (order < 0 || order > hsh::kMaxOrder)
    throw hsh::Error("model order " + std::to_string(order) + " out of range [0, " +
                     std::to_string(hsh::kMaxOrder) + "]");
  if (const std::string why = ThetaHWarpProblem(family, theta_h_warp); !why.empty()) throw hsh::Error("model " + why);
  if (const std::string why = DegreeCapsProblem(family, order, caps); !why.empty()) throw hsh::Error("model " + why);
  auto basis = hsh::MakeBasis(family, order, hsh::Part::kReciprocal, theta_h_warp, caps);
  using Key = std::tuple<int, int, int, int>;
  std::set<Key> known;
  for (const auto& b : basis->index()) known.insert({b.n, b.m, b.p, b.q});
  std::set<Key> seen;
  for (const auto& b : index) {
    const Key key{b.n, b.m, b.p, b.q};
    const std::string name = "(" + std::to_string(b.n) + ", " + std::to_string(b.m) + ", " +
                             std::to_string(b.p) + ", " + std::to_string(b.q) + ")";
    if (!known.count(key))
      throw hsh::Error("model index entry " + name + " is not a function of " + basis->name());
    if (!seen.insert(key).second) throw hsh::Error("model index entry " + name + " appears twice");
  }
  return basis;
}

}  // namespace hshfit
