# Install rules and the Debian package (CPack) of stewartd. Included by
# firmware/stewartd/CMakeLists.txt after the stewartd target is defined:
#   include(${CMAKE_CURRENT_SOURCE_DIR}/packaging/install.cmake)
#
# Layout: the binary in <prefix>/bin; the configuration, the platform files
# and the systemd unit go to /etc/stewart and /lib/systemd/system when the
# prefix is /usr (the package, Debian's places), else below the prefix
# (<prefix>/etc/stewart, <prefix>/lib/systemd/system). That choice is made at
# install time (install_files.cmake), because CPack installs with a prefix
# other than the configured one.
include_guard(GLOBAL)
include(GNUInstallDirs)

set(_stewart_pkg_dir ${CMAKE_CURRENT_LIST_DIR})
set(_stewart_cfg_dir ${PROJECT_SOURCE_DIR}/firmware/config)
set(STEWART_PACKAGE_NAME stewart-motion-base)

if(TARGET stewartd)
  install(TARGETS stewartd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "packaging: no stewartd target (STEWART_BUILD_TOOLS=OFF?): install and package hold the configuration and unit only")
endif()

set(_stewart_configs "")
if(EXISTS ${_stewart_cfg_dir}/stewartd.toml)
  list(APPEND _stewart_configs ${_stewart_cfg_dir}/stewartd.toml)
else()
  message(STATUS "packaging: ${_stewart_cfg_dir}/stewartd.toml not there yet: not installed")
endif()
file(GLOB _stewart_platforms CONFIGURE_DEPENDS ${_stewart_cfg_dir}/platforms/*.toml)

install(CODE "
set(STEWART_INSTALL_CONFIGS \"${_stewart_configs}\")
set(STEWART_INSTALL_PLATFORMS \"${_stewart_platforms}\")
set(STEWART_INSTALL_UNIT \"${_stewart_pkg_dir}/stewartd.service\")
set(STEWART_INSTALL_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")")
install(SCRIPT ${_stewart_pkg_dir}/install_files.cmake)
install(FILES ${_stewart_pkg_dir}/README.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${STEWART_PACKAGE_NAME})

# ---- Debian package --------------------------------------------------------
find_program(STEWART_DPKG_DEB dpkg-deb)
find_program(STEWART_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(STEWART_DPKG_DEB)
  set(CPACK_GENERATOR DEB)
else()
  set(CPACK_GENERATOR TGZ)
  message(STATUS "packaging: dpkg-deb not found: cpack builds a .tar.gz (install dpkg-dev for the .deb)")
endif()
set(CPACK_PACKAGE_NAME ${STEWART_PACKAGE_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "Stewart motion-base project")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Stewart-platform motion-base controller firmware (stewartd)")
set(CPACK_PACKAGE_DESCRIPTION "stewartd runs a six-legged Stewart motion base: fully adaptive synchronised\ncontrol on a simulated plant or CiA 402 servo drives on CAN, with a systemd\nunit (Type=notify, service watchdog) and its configuration in /etc/stewart.")
set(CPACK_PACKAGE_CONTACT "Stewart motion-base firmware team <firmware@stewart-motion-base.invalid>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "rt-tests")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
if(STEWART_DPKG_SHLIBDEPS AND NOT CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  # Without it Depends: is what the binary links on Debian 12.
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.34), libstdc++6 (>= 12), libgcc-s1, libsystemd0")
endif()
# Install with DESTDIR=<staging> and prefix /usr, so install_files.cmake puts
# the configuration in /etc and the unit in /lib/systemd/system.
# (With CPACK_SET_DESTDIR CPack takes the prefix from CPACK_INSTALL_PREFIX.)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)
# RelWithDebInfo is 60 MB with its debug info; the package ships it stripped.
set(CPACK_STRIP_FILES ON)
# dpkg keeps an operator's edits of these on upgrade.
set(_stewart_conffiles "")
foreach(f ${_stewart_configs})
  get_filename_component(n ${f} NAME)
  string(APPEND _stewart_conffiles "/etc/stewart/${n}\n")
endforeach()
foreach(f ${_stewart_platforms})
  get_filename_component(n ${f} NAME)
  string(APPEND _stewart_conffiles "/etc/stewart/platforms/${n}\n")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/packaging/conffiles "${_stewart_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/packaging/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_SOURCE_IGNORE_FILES "/build/;/\\\\.git/")
include(CPack)
