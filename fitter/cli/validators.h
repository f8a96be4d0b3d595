// Private to the CLI: CLI11 validators for option values, so that a bad
// value is a usage error (exit 2, CONVENTIONS 7) reported before any work,
// with the option and the valid values named.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace hshfit::cli {

// A finite number in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator FiniteIn(double lo, double hi);
// A finite number in the open interval (lo, hi).
CLI::Validator FiniteBetween(double lo, double hi);
// A finite number in (lo, hi].
CLI::Validator FiniteAbove(double lo, double hi);
// A whole number without a sign (CLI11 would wrap "-1" into an unsigned).
CLI::Validator Unsigned();
// A name that `parse` accepts; `parse` throws hsh::Error listing the valid
// names (the *FromString functions), which becomes the message.
CLI::Validator NameOf(const std::function<void(const std::string&)>& parse);

}  // namespace hshfit::cli
