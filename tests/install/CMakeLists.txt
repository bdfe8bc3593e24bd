# Tests of the install rules and the Debian package
# (firmware/stewartd/packaging/install.cmake): install the build tree into
# scratch roots and look at what arrived; build the .deb and list it.
find_program(STEWART_SYSTEMD_ANALYZE systemd-analyze)
set(_args
  -DBUILD_DIR=${CMAKE_BINARY_DIR}
  -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch
  -DHAVE_STEWARTD=$<TARGET_EXISTS:stewartd>
  -DCPACK=${CMAKE_CPACK_COMMAND}
  -DDPKG_DEB=${STEWART_DPKG_DEB}
  -DSYSTEMD_ANALYZE=${STEWART_SYSTEMD_ANALYZE}
  -DHELP2MAN=${STEWART_HELP2MAN})
foreach(mode prefix destdir_usr deb)
  add_test(NAME install.${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} ${_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
  set_tests_properties(install.${mode} PROPERTIES LABELS integration TIMEOUT 300)
endforeach()
