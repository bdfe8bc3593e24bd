# Install-time half of install.cmake: puts one role's configuration, platform
# and drive files and systemd unit where the install prefix calls for. Prefix
# /usr (the Debian packages, or `DESTDIR=root cmake --install b --prefix
# /usr`): /etc/stewart and /lib/systemd/system, as Debian 12 places them (FHS:
# /usr holds no host configuration). Any other prefix: below it, so a scratch
# install stays in its folder. file(INSTALL) adds $ENV{DESTDIR} itself.
# Set before it (install(CODE)): STEWART_INSTALL_CONFIGS (and, to rename them,
# STEWART_INSTALL_CONFIGS_AS), STEWART_INSTALL_PLATFORMS, STEWART_INSTALL_DRIVES,
# STEWART_INSTALL_UNIT (one or more units), STEWART_INSTALL_SYSUSERS (to
# /usr/lib/sysusers.d/stewart.conf), STEWART_INSTALL_UDEV (to /lib/udev/rules.d);
# each may be empty.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_etc /etc/stewart)
  set(_unit /lib/systemd/system)
  set(_udev /lib/udev/rules.d)
else()
  set(_etc "${CMAKE_INSTALL_PREFIX}/${STEWART_INSTALL_SYSCONFDIR}/stewart")
  set(_unit "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
  set(_udev "${CMAKE_INSTALL_PREFIX}/lib/udev/rules.d")
endif()
set(_sysusers "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d")
set(_mode PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
if(STEWART_INSTALL_CONFIGS AND STEWART_INSTALL_CONFIGS_AS)
  file(INSTALL DESTINATION "${_etc}" TYPE FILE ${_mode} FILES ${STEWART_INSTALL_CONFIGS} RENAME ${STEWART_INSTALL_CONFIGS_AS})
elseif(STEWART_INSTALL_CONFIGS)
  file(INSTALL DESTINATION "${_etc}" TYPE FILE ${_mode} FILES ${STEWART_INSTALL_CONFIGS})
endif()
if(STEWART_INSTALL_PLATFORMS)
  file(INSTALL DESTINATION "${_etc}/platforms" TYPE FILE ${_mode} FILES ${STEWART_INSTALL_PLATFORMS})
endif()
if(STEWART_INSTALL_DRIVES)
  file(INSTALL DESTINATION "${_etc}/drives" TYPE FILE ${_mode} FILES ${STEWART_INSTALL_DRIVES})
endif()
if(STEWART_INSTALL_UNIT)
  file(INSTALL DESTINATION "${_unit}" TYPE FILE ${_mode} FILES ${STEWART_INSTALL_UNIT})
endif()
if(STEWART_INSTALL_SYSUSERS)
  file(INSTALL DESTINATION "${_sysusers}" TYPE FILE ${_mode} FILES "${STEWART_INSTALL_SYSUSERS}" RENAME stewart.conf)
endif()
if(STEWART_INSTALL_UDEV)
  file(INSTALL DESTINATION "${_udev}" TYPE FILE ${_mode} FILES "${STEWART_INSTALL_UDEV}")
endif()
# One install(CODE) + install(SCRIPT) pair per role: clear for the next.
unset(STEWART_INSTALL_CONFIGS)
unset(STEWART_INSTALL_CONFIGS_AS)
unset(STEWART_INSTALL_PLATFORMS)
unset(STEWART_INSTALL_DRIVES)
unset(STEWART_INSTALL_UNIT)
unset(STEWART_INSTALL_SYSUSERS)
unset(STEWART_INSTALL_UDEV)
