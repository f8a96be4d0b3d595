// PLACEHOLDER: replaced by the real subcommand.
#include "cli.h"
namespace hshfit::cli {
void RegisterEval(CLI::App&, Runner*) {}
}  // namespace hshfit::cli
