#include "hshfit/model.h"

#include <set>
#include <tuple>

#include "hsh/error.h"

namespace hshfit {

std::string ToString(Target t) { return t == Target::kBrdf ? "brdf" : "brdf-coscos"; }

Target TargetFromString(const std::string& name) {
  if (name == "brdf") return Target::kBrdf;
  if (name == "brdf-coscos") return Target::kBrdfCosCos;
  throw hsh::Error("unknown target '" + name + "' (valid: brdf, brdf-coscos)");
}

std::unique_ptr<hsh::Basis> Model::MakeBasis() const {
  if (order < 0 || order > hsh::kMaxOrder)
    throw hsh::Error("model order " + std::to_string(order) + " out of range [0, " +
                     std::to_string(hsh::kMaxOrder) + "]");
  auto basis = hsh::MakeBasis(family, order);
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
