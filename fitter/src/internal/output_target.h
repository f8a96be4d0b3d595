// Private: where an atomic write of the output `path` lands, shared by the
// two atomic writers (WriteFileAtomically for text and MERL, h5::WriteAtomically
// for HDF5). Both write a temporary file next to the final name and rename it
// onto that name, so a failure never leaves a partial file and never touches
// an existing one. A rename replaces whatever node has the name, which is
// right only for regular files:
// - `path` a symbolic link (or a chain of them) to a regular file: the write
//   goes through the link. The link's final target is replaced atomically
//   (the temporary file is made in the target's directory) and the link
//   stays, as editors and cp do: a user who links an output into a data store
//   keeps the link, and nobody's file is turned into a copy.
// - `path` a dangling link, or an existing node that is not a regular file
//   (character or block device, FIFO, socket, directory): refused with an
//   hsh::Error naming it. A rename would replace the node (as root,
//   `-o /dev/null` would replace the system's), and writing into it could not
//   be atomic, so hshfit does neither.
#pragma once

#include <string>

namespace hshfit::internal {

// The regular file (existing or not) that an atomic write of `path` replaces:
// `path` itself, or the final target of the link `path`. Throws hsh::Error
// "<path>: ..." in the refused cases above.
std::string AtomicOutputTarget(const std::string& path);

// A temporary name in the directory of `target` for an atomic write.
std::string TemporaryNameFor(const std::string& target);

}  // namespace hshfit::internal
