// PLACEHOLDER: replaced by the real subcommand.
#include "cli.h"
namespace hshfit::cli {
void RegisterInfo(CLI::App&, Runner*) {}
}  // namespace hshfit::cli
