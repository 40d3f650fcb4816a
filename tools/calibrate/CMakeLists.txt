# fs::calibrate: the wearer's aim calibration behind `fingersight calibrate` (see README.md).
# The runtime's colour target finder on a clip or a camera; toml++ (header-only, as in
# firmware/src/config.cc) updates the wearer profile. Nothing in the runtime needs it.
fs_add_library(NAME calibrate SOURCES calibrate.cc
  PUBLIC_DEPS fs::firmware fs::drivers fs::vision)
