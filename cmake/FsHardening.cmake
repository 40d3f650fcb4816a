# Hardening flags for the packaged builds (presets host-release and rpi4-release set
# FS_HARDENING=ON): what Debian's `dpkg-buildflags` gives with DEB_BUILD_MAINT_OPTIONS=hardening=+all,
# spelled out because the packages are made by CPack, not by debhelper:
#   -fstack-protector-strong, -fstack-clash-protection        stack smashing and stack clash
#   -D_FORTIFY_SOURCE=2 (needs -O: Release builds have -O3)   checked libc calls (__read_chk ...)
#   -Wformat -Werror=format-security                          no printf from a non-literal format
#   -fcf-protection (amd64), -mbranch-protection=standard (arm64)   control-flow protection
#   -Wl,-z,relro -Wl,-z,now                                   read-only GOT after relocation
#   PIE                                                       position-independent executables
# Not with sanitizers (host-asan, host-tsan, host-fuzz): their runtimes replace the libc calls
# FORTIFY redirects, and they leave FS_HARDENING at its default, OFF.
option(FS_HARDENING "Debian's hardening=+all compiler and linker flags (packaged builds)" OFF)

if(FS_HARDENING AND FS_SANITIZE)
  message(FATAL_ERROR "FS_HARDENING=ON with FS_SANITIZE=${FS_SANITIZE}: the sanitizers' "
                      "runtimes and _FORTIFY_SOURCE do not mix; turn one off")
endif()

if(FS_HARDENING)
  include(CheckPIESupported)
  check_pie_supported(LANGUAGES CXX)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fstack-protector-strong -fstack-clash-protection
                      -Wformat -Werror=format-security
                      # A toolchain that defines it already (Ubuntu's) would warn about the
                      # redefinition, an error under -Werror.
                      -U_FORTIFY_SOURCE -D_FORTIFY_SOURCE=2)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    add_compile_options(-fcf-protection)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    add_compile_options(-mbranch-protection=standard)
  endif()
  add_link_options(-Wl,-z,relro -Wl,-z,now)
endif()
