// Private to the hshfit executable: how subcommands plug into main() and
// share output conventions (CONVENTIONS.md section 7).
//
// Each subcommand lives in cmd_<name>.cpp and provides Register<Name>(app,
// run): it adds its CLI11 subcommand and, when chosen, stores in *run the
// function that does the work and returns the exit status. Errors are thrown
// (hsh::Error -> exit 1 with one line on stderr; CLI11 errors -> exit 2).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace hshfit::cli {

using Runner = std::function<int()>;

void RegisterSynth(CLI::App& app, Runner* run);
void RegisterConvert(CLI::App& app, Runner* run);
void RegisterInfo(CLI::App& app, Runner* run);
void RegisterBasis(CLI::App& app, Runner* run);
void RegisterFit(CLI::App& app, Runner* run);
void RegisterEval(CLI::App& app, Runner* run);
void RegisterReciprocity(CLI::App& app, Runner* run);
void RegisterExport(CLI::App& app, Runner* run);

// The whole command line as typed (for model provenance).
const std::string& CommandLine();

// Prints `j` as one JSON object on stdout when `json`, else `human` (which
// should end with a newline).
void Emit(bool json, const nlohmann::json& j, const std::string& human);

// Adds the --json flag to a subcommand.
void AddJsonFlag(CLI::App* sub, bool* json);

}  // namespace hshfit::cli
