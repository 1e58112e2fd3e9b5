// bmd: Bilateral Mesh Denoising on the command line. Each subcommand lives in
// its own cmd_*.cpp; this file parses and maps errors to exit codes.
//
// Exit codes: 0 success; 1 a file or mesh problem (unreadable input, output
// exists, invalid mesh); 2 a usage problem (unknown option, value out of range).
#include "common.h"

#include "core/errors.h"

#include "huge_pages.h"
#include "signals.h"

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace bmd::cli;
  bmd::app::remove_temporaries_on_signals();  // Ctrl+C during a save leaves no temporary file
  bmd::app::use_huge_pages();  // the heap on 2 MiB pages (huge_pages.h says why)
  CLI::App app{"bmd: Bilateral Mesh Denoising (Fleishman, Drori, Cohen-Or 2003) for OBJ, PLY, OFF and STL meshes.\n"
               "Vertex indices are 0-based in file order. Exit codes: 0 ok, 1 file or mesh problem, 2 usage problem."};
  app.set_version_flag("--version", std::string("bmd ") + BMD_VERSION);
  app.require_subcommand(1);
  app.get_formatter()->column_width(40);

  const std::vector<Subcommand> commands = {add_denoise(app), add_noise(app), add_metrics(app), add_info(app),
                                            add_estimate(app), add_sweep(app), add_tile(app), add_merge(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    std::string msg;
    for (const auto& c : commands)
      if (c.app->parsed()) msg = leftover_message(*c.app);
    if (msg.empty()) {
      app.exit(e);
      return kExitUsage;
    }
    std::cerr << "bmd: " << msg << "\nRun with --help for more information.\n";
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const bmd::InvalidArgument& e) {
    std::cerr << "bmd: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "bmd: error: " << e.what() << "\n";
    return kExitFile;
  }
  return 0;
}
