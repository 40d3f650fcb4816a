# fs::firmware — wires drivers and vision: config, the bench, (next) policy, scheduler, loop.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# toml++ is used header-only (see config.cc).

fs_add_library(NAME firmware SOURCES
  src/bench.cc
  src/config.cc
  src/contact.cc
  src/frame_view.cc
  src/loop.cc
  src/pipeline.cc
  src/policy.cc
  src/scheduler.cc
  src/tactor_thread.cc
  src/truth.cc
  PUBLIC_DEPS fs::vision fs::drivers
  DEPS nlohmann_json::nlohmann_json)

find_package(Threads REQUIRED)
target_link_libraries(fs_firmware PUBLIC Threads::Threads)

fs_add_executable(NAME fingersight SOURCES src/main.cc DEPS fs::firmware CLI11::CLI11)
