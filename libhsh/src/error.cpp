#include "hsh/error.h"

#include <string>

namespace hsh::internal {

void FailCheck(const char* file, int line, const char* cond, const std::string& msg) {
  throw PreconditionError(msg + " (check '" + cond + "' failed at " + file + ":" +
                          std::to_string(line) + ")");
}

}  // namespace hsh::internal
