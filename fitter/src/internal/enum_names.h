// Private: the to/from-string functions of a user-nameable enum (STYLE 2)
// from one table of {value, name} entries, so the CLI flags, file attributes
// and error messages share the same names.
#pragma once

#include <string>
#include <vector>

#include "hsh/error.h"

namespace hshfit::internal {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

template <typename Enum, size_t N>
std::string EnumToString(const EnumName<Enum> (&table)[N], Enum value, const char* what) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  throw hsh::PreconditionError(std::string("unknown ") + what);
}

// Throws hsh::Error "unknown <what> '<name>' (valid: a, b, ...)".
template <typename Enum, size_t N>
Enum EnumFromString(const EnumName<Enum> (&table)[N], const std::string& name, const char* what) {
  std::string valid;
  for (const auto& e : table) {
    if (name == e.name) return e.value;
    valid += (valid.empty() ? "" : ", ") + std::string(e.name);
  }
  throw hsh::Error(std::string("unknown ") + what + " '" + name + "' (valid: " + valid + ")");
}

template <typename Enum, size_t N>
std::vector<Enum> AllEnumValues(const EnumName<Enum> (&table)[N]) {
  std::vector<Enum> all;
  for (const auto& e : table) all.push_back(e.value);
  return all;
}

}  // namespace hshfit::internal
