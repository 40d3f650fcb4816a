// fingersight: the ring's program. Parses the command line and hands over to one subcommand
// (one file each, *_command.cc); the libraries below know no flag names.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <string>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"fingersight - finger-worn camera ring that guides a hand-held tool by vibration"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("fingersight ") + FS_VERSION);
  using namespace fs::fingersight;
  const std::array commands = {AddBench(app),       AddRun(app),  AddSafeOff(app),
                               AddStudy(app),       AddSweep(app), AddCalibrate(app),
                               AddListCameras(app), AddKeys(app), AddHelp(app),
                               AddVersion(app)};
  ShowDefaults(app);
  // A first word that is no command and no flag: say which command it is likely to be.
  if (argc > 1 && argv[1][0] != '-' && !IsCommand(app, argv[1])) {
    const std::string near = NearestCommand(app, argv[1]);
    std::fprintf(stderr, "fingersight: no command '%s'%s (see fingersight --help)\n", argv[1],
                 near.empty() ? "" : (" (did you mean " + near + "?)").c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line: what was wrong and where to look.
    std::string sub;
    for (const CLI::App* c : app.get_subcommands()) sub = c->get_name();
    std::fprintf(stderr, "fingersight: %s (see fingersight %s%s--help)\n", e.what(), sub.c_str(),
                 sub.empty() ? "" : " ");
    return 2;
  }
  for (const Command& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return 0;
}
