// Private to the CLI: loading measurements from any supported file, and the
// checks every subcommand makes on its inputs and outputs.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "hshfit/importers.h"
#include "hshfit/measurements.h"

namespace hshfit::cli {

// What a subcommand that imports a file was told about it: --format,
// --quantity (ImportOptions::quantity) and, for plain CSV, --degrees.
struct ImportFlags {
  std::string format = "auto";
  std::string quantity;  // "" (not given), "brdf" or "brdf_cos"
  bool degrees = false;
};

// Adds --format, --quantity and --degrees to a subcommand that imports a
// file (the values are checked by CLI11: a bad one is a usage error, exit 2).
void AddImportFlags(CLI::App* sub, ImportFlags* flags);

// Imports `path` as the flags say (importers.h) and prints the importers'
// notes and warnings on stderr ("hshfit: note: ..." / "hshfit: warning:
// ..."). `format` receives the format read (detected or given), `notes` the
// notes.
Measurements LoadMeasurements(const std::string& path, const ImportFlags& flags = {},
                              InputFormat* format = nullptr, ImportNotes* notes = nullptr);

// data.Channel(name); throws hsh::Error naming `path` and the channels when
// there is no such channel.
Measurements SelectChannel(const Measurements& data, const std::string& name, const std::string& path);

// Throws hsh::Error when `output` names the same file as one of `inputs`
// (same device and inode, whatever the spelling or the links), so writing it
// would destroy that input. Nonexistent files never match.
void RefuseOverwritingInput(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace hshfit::cli
