// Errors raised by libhsh and the fitter, in two tiers. The library never
// exits: it throws hsh::Error for bad input or a failed computation (the
// caller can act on it; graceful catches such as a failed texel catch only
// this), and hsh::PreconditionError for a programming error (a violated
// precondition: a bug in the caller, never caught as a data error). Only the
// CLI's main() turns errors into an exit status ("error: ..." for the first,
// "internal error: ..." for the second).
#pragma once

#include <stdexcept>
#include <string>

namespace hsh {

// An error the user can act on: the message names the file, dataset, row or
// option that is wrong.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// A precondition of a library call was violated (a programming error in the
// caller, e.g. matrices of mismatched shapes). Thrown, never aborted, so
// tests can check preconditions. Deliberately not an hsh::Error: a
// `catch (const hsh::Error&)` that degrades gracefully must not hide a bug.
class PreconditionError : public std::logic_error {
 public:
  explicit PreconditionError(const std::string& what) : std::logic_error(what) {}
};

namespace internal {
[[noreturn]] void FailCheck(const char* file, int line, const char* cond, const std::string& msg);
}  // namespace internal

}  // namespace hsh

// HSH_CHECK(cond, message): throws hsh::PreconditionError naming the condition.
#define HSH_CHECK(cond, msg)                                                  \
  do {                                                                        \
    if (!(cond)) ::hsh::internal::FailCheck(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)
