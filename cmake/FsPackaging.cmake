# Debian packages (CPack DEB), one per component:
#   fingersight            /usr/bin/fingersight, /etc/fingersight/fingersight.toml (conffile), the
#                          systemd unit, the udev rule, docs, and the libcamera module's source
#                          with /usr/share/fingersight/build-libcamera-module (for Raspberry Pi OS)
#   fingersight-libcamera  /usr/lib/fingersight/fs_camera_libcamera.so, built against the build
#                          root's Debian libcamera (12: 0.0.3, soname libcamera.so.0.0.3; 13: 0.4).
#                          Raspberry Pi OS ships its own libcamera with another soname, so there
#                          this package does not install: build the module on the Pi instead
#                          (README, "On the board").
# The architecture follows the build: amd64 on the host, arm64 from the rpi4-release cross preset.
# The version carries the Debian release of the build root, whose libraries dpkg-shlibdeps turns
# into Depends: 0.1.0~deb12 from Debian 12, 0.1.0~deb13 from Debian 13 (tools/dev package,
# tools/dev trixie-package). `~` sorts below anything, as in backports' ~bpo12: both sort below
# a plain 0.1.0 (a package of that release from elsewhere replaces these) and below the next
# release (0.1.0~deb13 < 0.1.1~deb12), and the newer suite's is the newer package (0.1.0~deb12
# < 0.1.0~deb13), so upgrading the OS from 12 to 13 upgrades the ring, never the other way.
#   cpack --config build/<preset>/CPackConfig.cmake     (tools/dev package does both)

set(FS_PACKAGING_DIR ${CMAKE_CURRENT_LIST_DIR}/packaging)

# What the fingersight package carries besides the install rules of the modules.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/fingersight
        COMPONENT fingersight)
install(PROGRAMS ${FS_PACKAGING_DIR}/build-libcamera-module DESTINATION share/fingersight
        COMPONENT fingersight)
install(FILES ${PROJECT_SOURCE_DIR}/drivers/src/libcamera_source.cc
              ${PROJECT_SOURCE_DIR}/drivers/src/libcamera_controls.cc
              ${PROJECT_SOURCE_DIR}/drivers/src/libcamera_controls.h
              ${PROJECT_SOURCE_DIR}/drivers/src/log_tail.h
              ${PROJECT_SOURCE_DIR}/drivers/src/rgb_to_i420.cc
              ${PROJECT_SOURCE_DIR}/drivers/src/rgb_to_i420.h
        DESTINATION share/fingersight/libcamera-module/src COMPONENT fingersight)
install(FILES ${PROJECT_SOURCE_DIR}/drivers/include/fs/drivers/libcamera_module.h
              ${PROJECT_SOURCE_DIR}/drivers/include/fs/drivers/frame_source.h
        DESTINATION share/fingersight/libcamera-module/include/fs/drivers COMPONENT fingersight)
install(FILES ${PROJECT_SOURCE_DIR}/base/include/fs/base/status.h
              ${PROJECT_SOURCE_DIR}/base/include/fs/base/frame_size.h
        DESTINATION share/fingersight/libcamera-module/include/fs/base COMPONENT fingersight)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(FS_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(FS_DEB_ARCH amd64)
else()
  set(FS_DEB_ARCH ${CMAKE_SYSTEM_PROCESSOR})
endif()

# A cross build runs in the root whose :arm64 libraries it links, so /etc/debian_version names
# their release too.
file(READ /etc/debian_version FS_DEBIAN_VERSION)
string(STRIP "${FS_DEBIAN_VERSION}" FS_DEBIAN_VERSION)
if(NOT FS_DEBIAN_VERSION MATCHES "^([0-9]+)")
  message(FATAL_ERROR "/etc/debian_version says '${FS_DEBIAN_VERSION}', not a Debian release: "
                      "build the packages on Debian 12 or 13 (tools/dev package, tools/dev "
                      "trixie-package)")
endif()
set(FS_DEBIAN_RELEASE ${CMAKE_MATCH_1})
set(FS_DEB_VERSION ${PROJECT_VERSION}~deb${FS_DEBIAN_RELEASE})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fingersight)
set(CPACK_PACKAGE_VERSION ${FS_DEB_VERSION})
set(CPACK_PACKAGE_VENDOR "FingerSight")
set(CPACK_PACKAGE_CONTACT "FingerSight developers <fingersight@localhost>")
# No CPACK_PACKAGE_DESCRIPTION_SUMMARY: each package's description starts with its own summary
# line (continuation lines without leading spaces; CPack indents them).
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# tools/dev trixie-package gives cpack its own directory (-B build/packages-trixie).
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_SOURCE_DIR}/build/packages)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL fingersight libcamera)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${FS_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies from dpkg-shlibdeps, which reads the arm64 packages' shlibs/symbols just
# as well when cross-building (the :arm64 runtime libraries are installed with the -dev ones).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)

set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_NAME fingersight)
set(CPACK_DEBIAN_FINGERSIGHT_DESCRIPTION
    "finger-worn camera ring that guides a hand-held tool by vibration
The ring's runtime for a Raspberry Pi 4: camera in (libcamera through the
fingersight-libcamera module, or V4L2), vision and guidance, four vibration
motors out on GPIO (libgpiod). Runs as the systemd service fingersight.")
# useradd/groupadd/usermod; passwd is priority required, listed all the same.
set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_DEPENDS "passwd")
set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_SUGGESTS "fingersight-libcamera (= ${FS_DEB_VERSION})")
configure_file(${FS_PACKAGING_DIR}/conffiles.in ${CMAKE_BINARY_DIR}/packaging/conffiles @ONLY)
foreach(script postinst prerm postrm)
  file(COPY ${FS_PACKAGING_DIR}/${script} DESTINATION ${CMAKE_BINARY_DIR}/packaging
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                        WORLD_READ WORLD_EXECUTE)
endforeach()
set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/packaging/conffiles ${CMAKE_BINARY_DIR}/packaging/postinst
    ${CMAKE_BINARY_DIR}/packaging/prerm ${CMAKE_BINARY_DIR}/packaging/postrm)
set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_LIBCAMERA_PACKAGE_NAME fingersight-libcamera)
set(CPACK_DEBIAN_LIBCAMERA_DESCRIPTION
    "libcamera camera source for fingersight (Debian ${FS_DEBIAN_RELEASE}'s libcamera ${LIBCAMERA_VERSION})
The module fingersight loads for camera.source = libcamera. It is built
against Debian ${FS_DEBIAN_RELEASE}'s libcamera ${LIBCAMERA_VERSION}; Raspberry Pi OS ships its own
libcamera (soname libcamera.so.0.5 or later): there, build the module on the
Pi with /usr/share/fingersight/build-libcamera-module instead of installing
this.")
set(CPACK_DEBIAN_LIBCAMERA_PACKAGE_DEPENDS "fingersight (= ${FS_DEB_VERSION})")

include(CPack)
