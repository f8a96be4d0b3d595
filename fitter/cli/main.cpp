// hshfit: fit scattered BRDF measurements with reciprocal hemispherical
// harmonics. Only this file turns errors into exit statuses:
// 0 success, 1 bad input or failed fit, 2 bad usage.
#include <cstdio>
#include <iostream>
#include <new>

#include "cli.h"
#include "hsh/error.h"

namespace hshfit::cli {
namespace {
std::string g_command_line;
}
const std::string& CommandLine() { return g_command_line; }

void Emit(bool json, const nlohmann::json& j, const std::string& human) {
  if (json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << human << std::flush;
  }
}

void AddJsonFlag(CLI::App* sub, bool* json) {
  sub->add_flag("--json", *json, "print one JSON object on stdout instead of the summary");
}
}  // namespace hshfit::cli

int main(int argc, char** argv) {
  using namespace hshfit::cli;
  for (int i = 0; i < argc; ++i) {
    if (i) g_command_line += ' ';
    g_command_line += argv[i];
  }
  CLI::App app{"hshfit " HSHFIT_VERSION
               ": reciprocal hemispherical-harmonic fits of BRDF measurements"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hshfit " HSHFIT_VERSION);
  Runner run;
  RegisterSynth(app, &run);
  RegisterConvert(app, &run);
  RegisterInfo(app, &run);
  RegisterBasis(app, &run);
  RegisterFit(app, &run);
  RegisterEval(app, &run);
  RegisterReciprocity(app, &run);
  RegisterExport(app, &run);
  if (argc > 1 && argv[1][0] != '-') {
    // CLI11 would say "A subcommand is required" for a misspelt one.
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "hshfit: usage error: unknown subcommand '" << argv[1] << "' (subcommands: " << names << ")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "hshfit: usage error: " << e.what() << "\n";
    return 2;
  }
  try {
    return run ? run() : 2;
  } catch (const hsh::PreconditionError& e) {
    // A bug, not bad input: reported as such (same status as other internal errors).
    std::cerr << "hshfit: internal error: " << e.what() << "\n";
    return 1;
  } catch (const hsh::Error& e) {
    std::cerr << "hshfit: error: " << e.what() << "\n";
    return 1;
  } catch (const CLI::Error& e) {
    std::cerr << "hshfit: usage error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // Where hshfit estimates a large allocation it refuses beforehand
    // (memory_budget.h), naming the file and the sizes; this is the rest.
    std::cerr << "hshfit: error: out of memory: " << g_command_line
              << " (the input or the options ask for more than the memory and ulimit allow)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hshfit: internal error: " << e.what() << "\n";
    return 1;
  }
}
