# Debian packages (CPack DEB), one per component:
#   fingersight            /usr/bin/fingersight, /etc/fingersight/fingersight.toml (conffile), the
#                          systemd unit, the udev rule, man pages, docs (the README with its
#                          images), and the libcamera module's source with
#                          /usr/share/fingersight/build-libcamera-module (for Raspberry Pi OS);
#                          on amd64 also the clip generator /usr/bin/fs_clipgen (the board build
#                          has no video files)
#   fingersight-libcamera  /usr/lib/fingersight/fs_camera_libcamera.so, built against the build
#                          root's Debian libcamera (12: 0.0.3, soname libcamera.so.0.0.3; 13: 0.4).
#                          Raspberry Pi OS ships its own libcamera with another soname, so there
#                          this package does not install: build the module on the Pi instead
#                          (README, "On the board").
# The architecture follows the build: amd64 on the host, arm64 from the rpi4-release cross preset.
# The version is upstream-revision plus the Debian release of the build root, whose libraries
# dpkg-shlibdeps turns into Depends: 0.1.0-1~deb12 from Debian 12, 0.1.0-1~deb13 from Debian 13
# (tools/dev package, tools/dev trixie-package). The revision (FS_DEB_REVISION, -1) numbers the
# packaging of one upstream version: a packaging fix ships as -2 without a new release, and
# the package is not "native", so its changelog is changelog.Debian.gz. `~` sorts below
# anything, as in backports' 1.0-1~bpo12+1: both sort below a plain 0.1.0-1 (a package of that
# release from elsewhere replaces these) and below the next release (0.1.0-1~deb13 <
# 0.1.1-1~deb12), and the newer suite's is the newer package (0.1.0-1~deb12 < 0.1.0-1~deb13), so
# upgrading the OS from 12 to 13 upgrades the ring, never the other way.
#   cpack --config build/<preset>/CPackConfig.cmake     (tools/dev package does both, then
#                                                        lintian on each .deb)

set(FS_PACKAGING_DIR ${CMAKE_CURRENT_LIST_DIR}/packaging)

# What the fingersight package carries besides the install rules of the modules. The README's
# images keep their paths beside it (docs/...), so its links work in /usr/share/doc/fingersight.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/fingersight
        COMPONENT fingersight)
file(STRINGS ${PROJECT_SOURCE_DIR}/README.md fs_readme_images REGEX "docs/[A-Za-z0-9_/.-]*[.]png")
string(REGEX MATCHALL "docs/[A-Za-z0-9_/.-]*[.]png" fs_readme_images "${fs_readme_images}")
list(REMOVE_DUPLICATES fs_readme_images)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
foreach(image IN LISTS fs_readme_images)
  get_filename_component(dir ${image} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${image} DESTINATION share/doc/fingersight/${dir}
          COMPONENT fingersight)
endforeach()
if(FS_WITH_VIDEO_FILES)
  install(TARGETS clipgen_tool RUNTIME DESTINATION bin COMPONENT fingersight)
endif()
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
              ${PROJECT_SOURCE_DIR}/base/include/fs/base/vector_clones.h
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
set(FS_DEB_REVISION 1 CACHE STRING "the Debian revision of the packages (0.1.0-REVISION~deb12)")
set(FS_DEB_VERSION ${PROJECT_VERSION}-${FS_DEB_REVISION}~deb${FS_DEBIAN_RELEASE})
if(FS_DEBIAN_RELEASE STREQUAL 12)
  set(FS_DEBIAN_SUITE bookworm)
elseif(FS_DEBIAN_RELEASE STREQUAL 13)
  set(FS_DEBIAN_SUITE trixie)
else()
  set(FS_DEBIAN_SUITE unstable)
endif()

# The project's address for the packages (Maintainer, the changelog's trailer, the copyright's
# Upstream-Contact): the FingerSight maintainers' list, the domain the project's own commits
# come from.
set(FS_DEB_MAINTAINER "FingerSight maintainers <maintainers@fingersight.fingersightring.example>")
# The date of the changelog's newest entry; it also dates the man pages (SOURCE_DATE_EPOCH), so
# a rebuild of the same tree makes the same files.
set(FS_CHANGELOG_DATE "Wed, 23 Dec 2026 23:00:00 +0000")
set(FS_SOURCE_DATE_EPOCH 1798066800)

# Per package: the machine-readable copyright, the changelog (gzip -n -9: no name or time in
# the header, as dh_compress does) and, where one is needed, lintian's overrides with the reason.
set(fs_pkg_dir ${CMAKE_BINARY_DIR}/packaging)
file(MAKE_DIRECTORY ${fs_pkg_dir})
configure_file(${FS_PACKAGING_DIR}/changelog.in ${fs_pkg_dir}/changelog @ONLY)
execute_process(COMMAND gzip -n -9 -c ${fs_pkg_dir}/changelog
                OUTPUT_FILE ${fs_pkg_dir}/changelog.Debian.gz COMMAND_ERROR_IS_FATAL ANY)
foreach(component fingersight libcamera)
  set(package fingersight)
  if(component STREQUAL libcamera)
    set(package fingersight-libcamera)
  endif()
  install(FILES ${FS_PACKAGING_DIR}/copyright ${fs_pkg_dir}/changelog.Debian.gz
          DESTINATION share/doc/${package} COMPONENT ${component})
endforeach()
install(FILES ${FS_PACKAGING_DIR}/fingersight-libcamera.lintian-overrides
        DESTINATION share/lintian/overrides RENAME fingersight-libcamera COMPONENT libcamera)

# Man pages: help2man on the host build's own programs (cmake/packaging/make-man-pages), at
# build time. The board build (cross) cannot run its arm64 program without qemu: it packages the
# host build's pages, FS_MAN_DIR (the same CLI; tools/dev package builds the host first).
if(CMAKE_CROSSCOMPILING)
  set(FS_MAN_DIR ${PROJECT_SOURCE_DIR}/build/host-release/man CACHE PATH
      "the host build's man pages, for the cross build's package")
  install(CODE "if(NOT EXISTS \"${FS_MAN_DIR}/fingersight.1.gz\")
  message(FATAL_ERROR \"no man pages in ${FS_MAN_DIR}: build the host first (cmake --build --preset host-release; tools/dev package does), or point FS_MAN_DIR at a host build's man/\")
endif()" COMPONENT fingersight)
  install(DIRECTORY ${FS_MAN_DIR}/ DESTINATION share/man/man1 COMPONENT fingersight
          FILES_MATCHING PATTERN "fingersight*.1.gz")
elseif(FS_SANITIZE)
  # Not from a sanitizer build (host-asan, host-tsan, host-fuzz): no package is made there, and
  # a sanitizer's report at exit would fail the build.
else()
  find_program(FS_HELP2MAN help2man)
  if(FS_HELP2MAN)
    set(fs_man_dir ${CMAKE_BINARY_DIR}/man)
    set(fs_man_make ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=${FS_SOURCE_DATE_EPOCH}
        ${FS_PACKAGING_DIR}/make-man-pages)
    set(fs_man_outputs ${fs_man_dir}/fingersight.1.gz)
    set(fs_man_commands COMMAND ${fs_man_make} $<TARGET_FILE:fingersight> fingersight
                        ${PROJECT_VERSION} ${fs_man_dir})
    set(fs_man_depends fingersight)
    if(FS_WITH_VIDEO_FILES)
      list(APPEND fs_man_outputs ${fs_man_dir}/fs_clipgen.1.gz)
      list(APPEND fs_man_commands COMMAND ${fs_man_make} $<TARGET_FILE:clipgen_tool> fs_clipgen
           ${PROJECT_VERSION} ${fs_man_dir}
           "synthetic finger-camera clips with per-frame ground truth, for the bench")
      list(APPEND fs_man_depends clipgen_tool)
    endif()
    add_custom_command(OUTPUT ${fs_man_outputs} ${fs_man_commands}
                       DEPENDS ${fs_man_depends} ${FS_PACKAGING_DIR}/make-man-pages
                       COMMENT "Making the man pages (help2man)")
    add_custom_target(fs_man_pages ALL DEPENDS ${fs_man_outputs})
    # fingersight-CMD.1.gz for each subcommand its --help lists, whichever those are.
    install(DIRECTORY ${fs_man_dir}/ DESTINATION share/man/man1 COMPONENT fingersight
            FILES_MATCHING PATTERN "*.1.gz")
  else()
    message(STATUS "No help2man: no man pages in the packages (apt install help2man; "
                   "tools/dev deps installs it)")
  endif()
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fingersight)
set(CPACK_PACKAGE_VERSION ${FS_DEB_VERSION})
set(CPACK_PACKAGE_VENDOR "FingerSight")
set(CPACK_PACKAGE_CONTACT "${FS_DEB_MAINTAINER}")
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
# useradd/groupadd/usermod; passwd is priority required, listed all the same. deb-systemd-helper
# and deb-systemd-invoke (the maintainer scripts) come with init-system-helpers.
set(CPACK_DEBIAN_FINGERSIGHT_PACKAGE_DEPENDS "passwd, init-system-helpers (>= 1.54~)")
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
set(CPACK_DEBIAN_LIBCAMERA_PACKAGE_SOURCE fingersight)
# Its postinst restarts a running ring so that it loads the new module; with it CPack writes no
# ldconfig postinst (its postrm it still writes: fingersight-libcamera.lintian-overrides).
configure_file(${FS_PACKAGING_DIR}/fingersight-libcamera.postinst
               ${CMAKE_BINARY_DIR}/packaging/libcamera/postinst COPYONLY)
file(CHMOD ${CMAKE_BINARY_DIR}/packaging/libcamera/postinst
     PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                 WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_LIBCAMERA_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/packaging/libcamera/postinst)
set(CPACK_DEBIAN_LIBCAMERA_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
