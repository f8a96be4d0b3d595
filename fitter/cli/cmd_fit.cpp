// PLACEHOLDER: replaced by the real subcommand.
#include "cli.h"
namespace hshfit::cli {
void RegisterFit(CLI::App&, Runner*) {}
}  // namespace hshfit::cli
