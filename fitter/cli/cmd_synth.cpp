// PLACEHOLDER: replaced by the real subcommand.
#include "cli.h"
namespace hshfit::cli {
void RegisterSynth(CLI::App&, Runner*) {}
}  // namespace hshfit::cli
