// fingersight list-cameras: what libcamera and V4L2 can see.
#include <cstdio>

#include "commands.h"
#include "fs/firmware/run.h"

namespace fs::fingersight {

Command AddListCameras(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("list-cameras", "list the cameras libcamera and V4L2 can see");
  return {cmd, [] { return firmware::ListCameras(stdout) ? 0 : 1; }};
}

}  // namespace fs::fingersight
