// PLACEHOLDER: replaced by the real subcommand.
#include "cli.h"
namespace hshfit::cli {
void RegisterConvert(CLI::App&, Runner*) {}
}  // namespace hshfit::cli
