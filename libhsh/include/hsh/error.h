// Errors raised by libhsh and the fitter. The library never exits: it throws
// hsh::Error (bad input, failed computation); only the CLI's main() turns
// errors into an exit status.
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
// caller, e.g. an order out of range). Thrown, never aborted, so tests can
// check preconditions.
class PreconditionError : public Error {
 public:
  explicit PreconditionError(const std::string& what) : Error(what) {}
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
