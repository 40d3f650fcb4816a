# Cross build for the Raspberry Pi 4 (64-bit Raspberry Pi OS bookworm / Debian 12 arm64) on a
# Debian 12 amd64 machine, with Debian's multiarch arm64 -dev packages as the "sysroot":
#   dpkg --add-architecture arm64
#   apt-get install g++-aarch64-linux-gnu qemu-user-static libgpiod-dev:arm64 ...  (tools/dev cross)
# The arm64 libraries live beside the host's in /usr/lib/aarch64-linux-gnu and the headers are
# shared (/usr/include, plus /usr/include/aarch64-linux-gnu), so the root is / and the compiler's
# multiarch directory keeps the two architectures apart.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Find arm64 libraries and CMake packages only in the arm64 multiarch directories (and the
# architecture-independent /usr/share), never the host's /usr/lib/x86_64-linux-gnu.
set(CMAKE_IGNORE_PREFIX_PATH "")
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config: the arm64 .pc files and the architecture-independent ones, nothing of the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# ctest (and gtest_discover_tests at build time) run the arm64 test programs under qemu-user.
# `-L /`: the arm64 loader and libraries are found through the multiarch paths of the real root
# (`-L /usr/aarch64-linux-gnu` hangs here).
find_program(FS_QEMU_AARCH64 qemu-aarch64-static)
if(FS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${FS_QEMU_AARCH64};-L;/)
endif()
