// Where an atomic write lands (output_target.h).
#include "internal/output_target.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "hsh/error.h"

namespace hshfit::internal {
namespace {

std::string KindOf(const std::filesystem::file_status& s) {
  namespace fs = std::filesystem;
  switch (s.type()) {
    case fs::file_type::directory: return "a directory";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

}  // namespace

std::string AtomicOutputTarget(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status own = fs::symlink_status(path, ec);
  if (ec || own.type() == fs::file_type::not_found) return path;  // a new file
  std::string target = path;
  if (own.type() == fs::file_type::symlink) {
    const fs::path resolved = fs::canonical(path, ec);
    if (ec)
      throw hsh::Error(path + ": a symbolic link whose target does not exist (or cannot be resolved); "
                              "refusing to write through it");
    target = resolved.string();
  }
  const fs::file_status s = fs::status(target, ec);
  if (ec) throw hsh::Error(path + ": cannot inspect the output (" + ec.message() + ")");
  if (s.type() != fs::file_type::regular)
    throw hsh::Error(path + ": is " + KindOf(s) +
                     ", not a regular file; refusing to write (outputs are written to a temporary file and "
                     "renamed into place, which would replace it)");
  return target;
}

std::string TemporaryNameFor(const std::string& target) {
  return target + ".tmp." + std::to_string(::getpid());
}

}  // namespace hshfit::internal
