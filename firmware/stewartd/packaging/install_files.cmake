# Install-time half of install.cmake: puts the configuration, the platform
# files and the systemd unit where the install prefix calls for. Prefix /usr
# (the Debian package, or `DESTDIR=root cmake --install b --prefix /usr`):
# /etc/stewart and /lib/systemd/system, as Debian 12 places them (FHS: /usr
# holds no host configuration). Any other prefix: below it, so a scratch
# install stays in its folder. file(INSTALL) adds $ENV{DESTDIR} itself.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_etc /etc/stewart)
  set(_unit /lib/systemd/system)
else()
  set(_etc "${CMAKE_INSTALL_PREFIX}/${STEWART_INSTALL_SYSCONFDIR}/stewart")
  set(_unit "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
endif()
if(STEWART_INSTALL_CONFIGS)
  file(INSTALL DESTINATION "${_etc}" TYPE FILE PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
       FILES ${STEWART_INSTALL_CONFIGS})
endif()
if(STEWART_INSTALL_PLATFORMS)
  file(INSTALL DESTINATION "${_etc}/platforms" TYPE FILE PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
       FILES ${STEWART_INSTALL_PLATFORMS})
endif()
file(INSTALL DESTINATION "${_unit}" TYPE FILE PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
     FILES "${STEWART_INSTALL_UNIT}")
