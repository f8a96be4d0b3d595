// hshfit: fit scattered BRDF measurements with reciprocal hemispherical
// harmonics. Only this file turns errors into exit statuses:
// 0 success, 1 bad input or failed fit, 2 bad usage.
#include <cstdio>
#include <iostream>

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
  } catch (const std::exception& e) {
    std::cerr << "hshfit: internal error: " << e.what() << "\n";
    return 1;
  }
}
