# Install rules and the Debian packages (CPack), one per role. Included by the
# top-level CMakeLists.txt after every program's target is defined.
#
#   stewart-motion-base-common  the platform descriptions and the drive profile
#                               (/etc/stewart/platforms, /etc/stewart/drives):
#                               what every role reads
#   stewart-controller          the controller PC: stewartd, its unit, the sim,
#                               one-bus and two-bus CAN configurations
#   stewart-host-tools          the host side and the operator's tools:
#                               stewartctl, stewart-can, stewart-platform,
#                               stewart-qualify, stewart-washout
#   stewart-hil-rig             the hardware-in-the-loop rig on a second PC:
#                               stewart-drive-sim, its unit and configuration
#
# Layout: the programs in <prefix>/bin; the configuration and the systemd
# units go to /etc/stewart and /lib/systemd/system when the prefix is /usr
# (the packages, Debian's places), else below the prefix (<prefix>/etc/stewart,
# <prefix>/lib/systemd/system). That choice is made at install time
# (install_files.cmake), because CPack installs with a prefix other than the
# configured one.
include_guard(GLOBAL)
include(GNUInstallDirs)

set(_stewart_pkg_dir ${CMAKE_CURRENT_LIST_DIR})
set(_stewart_cfg_dir ${PROJECT_SOURCE_DIR}/firmware/config)
set(STEWART_PACKAGE_NAME stewart-motion-base)

# --- what each role holds ----------------------------------------------------
set(_stewart_roles common controller host-tools hil-rig)
set(_stewart_pkg_common stewart-motion-base-common)
set(_stewart_pkg_controller stewart-controller)
set(_stewart_pkg_host-tools stewart-host-tools)
set(_stewart_pkg_hil-rig stewart-hil-rig)

set(_stewart_programs_controller stewartd)
set(_stewart_programs_host-tools stewartctl stewart-can stewart-platform stewart-qualify stewart-washout)
set(_stewart_programs_hil-rig stewart-drive-sim)
foreach(role controller host-tools hil-rig)
  foreach(p ${_stewart_programs_${role}})
    if(TARGET ${p})
      install(TARGETS ${p} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${role})
    else()
      message(STATUS "packaging: no ${p} target: ${_stewart_pkg_${role}} is without it")
    endif()
  endforeach()
endforeach()

# Man pages: help2man (Debian's, tools/packages.txt) turns each program's
# --help into section 1, gzipped as Debian ships them. It runs the programs,
# so not in a cross build. Run by name from PATH, so the pages say
# "Usage: stewartd", not the build tree's path.
set(_stewart_man_stewartd "motion-base controller of a six-legged Stewart platform (sim or CiA 402 drives on CAN)")
set(_stewart_man_stewartctl "drive stewartd as a motion-cueing host: commands, streams, telemetry, hostile input")
set(_stewart_man_stewart-can "send, receive and dump CAN frames on SocketCAN or the user-space bus")
set(_stewart_man_stewart-platform "validate a Stewart platform description and print the platform it describes")
set(_stewart_man_stewart-qualify "objective qualification tests of the motion base: frequency response, delay, turn-around")
set(_stewart_man_stewart-washout "the on-board classical washout on synthetic manoeuvres: CSV and figures")
set(_stewart_man_stewart-drive-sim "six simulated CiA 402 servo drives on the simulated plant, on CAN")
# In a cross build each program runs under the test emulator
# (CMAKE_CROSSCOMPILING_EMULATOR: qemu-user), through a wrapper of its name.
find_program(STEWART_HELP2MAN help2man)
find_program(STEWART_GZIP gzip)
set(_stewart_man_pages "")
set(_stewart_packaged "")
set(_stewart_man_ok OFF)
if(STEWART_HELP2MAN AND STEWART_GZIP AND (NOT CMAKE_CROSSCOMPILING OR CMAKE_CROSSCOMPILING_EMULATOR))
  set(_stewart_man_ok ON)
endif()
foreach(role controller host-tools hil-rig)
  foreach(p ${_stewart_programs_${role}})
    if(NOT TARGET ${p})
      continue()
    endif()
    list(APPEND _stewart_packaged ${p})
    if(NOT _stewart_man_ok)
      continue()
    endif()
    set(page ${CMAKE_BINARY_DIR}/man/${p}.1)
    set(path_dir $<TARGET_FILE_DIR:${p}>)
    if(CMAKE_CROSSCOMPILING)
      set(path_dir ${CMAKE_BINARY_DIR}/man/run)
      list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emu)
      file(GENERATE OUTPUT ${path_dir}/${p} CONTENT "#!/bin/sh\nexec ${emu} -0 ${p} $<TARGET_FILE:${p}> \"$@\"\n"
           FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
    endif()
    add_custom_command(OUTPUT ${page}.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
      COMMAND ${CMAKE_COMMAND} -E env "PATH=${path_dir}:$ENV{PATH}"
              ${STEWART_HELP2MAN} --no-info --no-discard-stderr --section=1 --version-string=${PROJECT_VERSION}
              "--name=${_stewart_man_${p}}" --source=stewart-motion-base --output=${page} ${p}
      COMMAND ${STEWART_GZIP} -9nf ${page}
      DEPENDS ${p} VERBATIM COMMENT "help2man: ${p}.1")
    list(APPEND _stewart_man_pages ${page}.gz)
    install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT ${role})
  endforeach()
endforeach()
if(_stewart_man_pages)
  add_custom_target(stewart-man ALL DEPENDS ${_stewart_man_pages})
elseif(NOT _stewart_man_ok)
  message(STATUS "packaging: help2man or gzip not found (or no emulator for a cross build): no man pages (tools/deps installs help2man)")
endif()
# What the packages ship, built: the aarch64 preset builds this beside its
# tests (its packages come from that cross build).
add_custom_target(stewart-packaged-programs)
if(_stewart_packaged)
  add_dependencies(stewart-packaged-programs ${_stewart_packaged})
endif()
if(_stewart_man_pages)
  add_dependencies(stewart-packaged-programs stewart-man)
endif()

file(GLOB _stewart_platforms CONFIGURE_DEPENDS ${_stewart_cfg_dir}/platforms/*.toml)
file(GLOB _stewart_drives CONFIGURE_DEPENDS ${_stewart_cfg_dir}/drives/*.dcf)
set(_stewart_etc_common "")
set(_stewart_etc_controller "")
foreach(f stewartd.toml stewartd-can.toml stewartd-can-udp.toml)
  if(EXISTS ${_stewart_cfg_dir}/${f})
    list(APPEND _stewart_etc_controller ${_stewart_cfg_dir}/${f})
  endif()
endforeach()
# The rig reads stewartd's configuration format ([platform], [sim], [can]):
# the two-bus CAN one, under its own name.
set(_stewart_etc_hil-rig ${_stewart_cfg_dir}/stewartd-can.toml)
set(_stewart_etc_hil-rig_as stewart-drive-sim.toml)

install(CODE "
set(STEWART_INSTALL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
set(STEWART_INSTALL_PLATFORMS \"${_stewart_platforms}\")
set(STEWART_INSTALL_DRIVES \"${_stewart_drives}\")
set(STEWART_INSTALL_UNIT \"${_stewart_pkg_dir}/stewart-can-link@.service\")
set(STEWART_INSTALL_SYSUSERS \"${_stewart_pkg_dir}/stewart.sysusers\")" COMPONENT common)
install(SCRIPT ${_stewart_pkg_dir}/install_files.cmake COMPONENT common)
install(DIRECTORY ${_stewart_pkg_dir}/examples/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_stewart_pkg_common}/examples
        COMPONENT common)
install(CODE "
set(STEWART_INSTALL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
set(STEWART_INSTALL_CONFIGS \"${_stewart_etc_controller}\")
set(STEWART_INSTALL_UNIT \"${_stewart_pkg_dir}/stewartd.service\")
set(STEWART_INSTALL_UDEV \"${_stewart_pkg_dir}/60-stewart.rules\")" COMPONENT controller)
install(SCRIPT ${_stewart_pkg_dir}/install_files.cmake COMPONENT controller)
install(CODE "
set(STEWART_INSTALL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
set(STEWART_INSTALL_CONFIGS \"${_stewart_etc_hil-rig}\")
set(STEWART_INSTALL_CONFIGS_AS \"${_stewart_etc_hil-rig_as}\")
set(STEWART_INSTALL_UNIT \"${_stewart_pkg_dir}/stewart-drive-sim.service\")" COMPONENT hil-rig)
install(SCRIPT ${_stewart_pkg_dir}/install_files.cmake COMPONENT hil-rig)
foreach(role ${_stewart_roles})
  install(FILES ${_stewart_pkg_dir}/README.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_stewart_pkg_${role}} COMPONENT ${role})
endforeach()

# ---- Debian packages -------------------------------------------------------
find_program(STEWART_DPKG_DEB dpkg-deb)
find_program(STEWART_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(STEWART_DPKG_DEB)
  set(CPACK_GENERATOR DEB)
else()
  set(CPACK_GENERATOR TGZ)
  message(STATUS "packaging: dpkg-deb not found: cpack builds .tar.gz files (install dpkg-dev for the .deb)")
endif()
set(CPACK_PACKAGE_NAME ${STEWART_PACKAGE_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "Stewart motion-base project")
set(CPACK_PACKAGE_CONTACT "Stewart motion-base firmware team <firmware@stewart-motion-base.invalid>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_ARCHIVE_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL ${_stewart_roles})
set(CPACK_COMPONENTS_GROUPING IGNORE)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
if(STEWART_DPKG_SHLIBDEPS AND NOT CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(_stewart_libs "")
else()
  # Without it Depends: is what the programs link on Debian 12.
  set(_stewart_libs "libc6 (>= 2.34), libstdc++6 (>= 12), libgcc-s1, libsystemd0, libssl3, libinih1")
  if(STEWART_WITH_GPIO)
    string(APPEND _stewart_libs ", libgpiod2")  # stewartd's GPIO lines (drivers/gpio)
  endif()
endif()
set(_stewart_common_dep "${_stewart_pkg_common} (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_COMMON_PACKAGE_NAME ${_stewart_pkg_common})
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
# Its files serve the programs of any architecture: "Multi-Arch: foreign",
# so the arm64 packages' dependency on it is met by the one package (Debian
# multiarch). CMake 3.25 cannot write the field: a post-build script adds it.
if(STEWART_DPKG_DEB)
  set(CPACK_POST_BUILD_SCRIPTS ${_stewart_pkg_dir}/multiarch.cmake)
endif()
# The postinst makes the user stewart with either.
set(CPACK_DEBIAN_COMMON_PACKAGE_DEPENDS "systemd | adduser")
set(CPACK_DEBIAN_COMMON_PACKAGE_RECOMMENDS "iproute2")
set(CPACK_DEBIAN_COMMON_DESCRIPTION "Stewart motion base: platform descriptions, drive profiles, service user, CAN links\n The reference platform (/etc/stewart/platforms) and the drive profile\n (DCF) of the reference actuator's drive (/etc/stewart/drives), read by\n the controller, the host tools and the hardware-in-the-loop rig; the\n service user stewart (sysusers.d) and stewart-can-link@.service, which\n brings a CAN link up at its bitrate.")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_NAME ${_stewart_pkg_controller})
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_DEPENDS "${_stewart_common_dep}")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_RECOMMENDS "systemd, can-utils")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_SUGGESTS "rt-tests, linux-image-rt-amd64 | linux-image-rt-arm64, stewart-host-tools")
set(CPACK_DEBIAN_CONTROLLER_DESCRIPTION "Stewart motion base: the controller PC's firmware (stewartd)\n stewartd runs a six-legged Stewart motion base: fully adaptive\n synchronised control on a simulated plant or on CiA 402 servo drives on\n CAN, with a systemd unit (Type=notify, service watchdog) and its\n configurations in /etc/stewart (sim, one-bus and two-bus CAN).")
set(CPACK_DEBIAN_HOST-TOOLS_PACKAGE_NAME ${_stewart_pkg_host-tools})
set(CPACK_DEBIAN_HOST-TOOLS_PACKAGE_DEPENDS "${_stewart_common_dep}")
set(CPACK_DEBIAN_HOST-TOOLS_PACKAGE_SUGGESTS "gnuplot-nox")
set(CPACK_DEBIAN_HOST-TOOLS_DESCRIPTION "Stewart motion base: host and operator tools\n stewartctl (drives stewartd as a host: its own protocol, Moog 6DOF2000E,\n output strings), stewart-can (CAN bus tool), stewart-platform (platform\n descriptions), stewart-qualify (the base's objective tests) and\n stewart-washout (the on-board washout's figures).")
set(CPACK_DEBIAN_HIL-RIG_PACKAGE_NAME ${_stewart_pkg_hil-rig})
set(CPACK_DEBIAN_HIL-RIG_PACKAGE_DEPENDS "${_stewart_common_dep}")
set(CPACK_DEBIAN_HIL-RIG_PACKAGE_RECOMMENDS "systemd, can-utils")
set(CPACK_DEBIAN_HIL-RIG_DESCRIPTION "Stewart motion base: the hardware-in-the-loop rig (stewart-drive-sim)\n Six simulated CiA 402 servo drives on the simulated plant, on this PC's\n CAN links: the other end of a controller PC's stewartd, with a systemd\n unit and its configuration (/etc/stewart/stewart-drive-sim.toml).")
if(_stewart_libs)
  foreach(role CONTROLLER HOST-TOOLS HIL-RIG)
    set(CPACK_DEBIAN_${role}_PACKAGE_DEPENDS "${CPACK_DEBIAN_${role}_PACKAGE_DEPENDS}, ${_stewart_libs}")
  endforeach()
endif()
# Install with DESTDIR=<staging> and prefix /usr, so install_files.cmake puts
# the configuration in /etc and the units in /lib/systemd/system.
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)
# RelWithDebInfo is 60 MB with its debug info; the packages ship it stripped.
set(CPACK_STRIP_FILES ON)
# dpkg keeps an operator's edits of these on upgrade. The role's maintainer
# scripts (debian/<role>.postinst, .postrm) go beside them, under the names
# dpkg reads.
function(_stewart_conffiles role)
  set(text "")
  foreach(f ${ARGN})
    string(APPEND text "${f}\n")
  endforeach()
  set(dir ${CMAKE_BINARY_DIR}/packaging/${role})
  file(WRITE ${dir}/conffiles "${text}")
  set(extra ${dir}/conffiles)
  foreach(script postinst postrm)
    if(EXISTS ${_stewart_pkg_dir}/debian/${role}.${script})
      configure_file(${_stewart_pkg_dir}/debian/${role}.${script} ${dir}/${script} COPYONLY)
      list(APPEND extra ${dir}/${script})
    endif()
  endforeach()
  string(TOUPPER ${role} r)
  set(CPACK_DEBIAN_${r}_PACKAGE_CONTROL_EXTRA ${extra} PARENT_SCOPE)
endfunction()
set(_c "")
foreach(f ${_stewart_platforms})
  get_filename_component(n ${f} NAME)
  list(APPEND _c /etc/stewart/platforms/${n})
endforeach()
foreach(f ${_stewart_drives})
  get_filename_component(n ${f} NAME)
  list(APPEND _c /etc/stewart/drives/${n})
endforeach()
_stewart_conffiles(common ${_c})
set(_c "")
foreach(f ${_stewart_etc_controller})
  get_filename_component(n ${f} NAME)
  list(APPEND _c /etc/stewart/${n})
endforeach()
_stewart_conffiles(controller ${_c})
_stewart_conffiles(hil-rig /etc/stewart/${_stewart_etc_hil-rig_as})
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_SOURCE_IGNORE_FILES "/build/;/\\\\.git/")
include(CPack)
