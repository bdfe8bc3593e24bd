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
if(NOT CMAKE_CROSSCOMPILING)
  foreach(mode prefix destdir_usr deb)
    add_test(NAME install.${mode}
      COMMAND ${CMAKE_COMMAND} -DMODE=${mode} ${_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
    set_tests_properties(install.${mode} PROPERTIES LABELS integration TIMEOUT 300)
  endforeach()
elseif(CMAKE_CROSSCOMPILING_EMULATOR AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  # The arm64 packages of the cross build (the aarch64 preset builds their
  # programs, stewart-packaged-programs): their contents, Architecture,
  # conffiles and man pages, Depends resolved against Debian's arm64
  # packages, every program's --help and stewartd --check-config on every
  # shipped configuration under qemu. Not labelled integration: the aarch64
  # stage runs it.
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "|" _emu)
  add_test(NAME install.deb_arm64
    COMMAND ${CMAKE_COMMAND} -DMODE=deb ${_args} "-DEMULATOR=${_emu}" -DARCH=arm64
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
  set_tests_properties(install.deb_arm64 PROPERTIES LABELS packaging TIMEOUT 300)
endif()

# The units under a real systemd: a Debian container (systemd-nspawn -b on a
# debootstrap'd root, cached in ~/.cache/stewart/nspawn-rootfs) installs the
# freshly built .debs with dpkg, then starts, checks and stops stewartd.service
# and stewart-drive-sim.service (systemd_units.py says what it checks). These
# machines' PID 1 is not systemd. Root only; exits 77 (SKIP) without root,
# debootstrap, systemd-nspawn, or a mirror for the first run. Wall clock on
# 2 cores: 11-16 s with the root cached (16-26 s beside stress-ng --cpu 2),
# +30-45 s to make it; TIMEOUT for a slow mirror, the script's own --timeout
# below it (a kill by CTest would leave the container running).
# Debian's python3 (stdlib only): a pyenv one may be first on PATH.
find_program(STEWART_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT STEWART_DEBIAN_PYTHON3)
  find_package(Python3 COMPONENTS Interpreter)
  set(STEWART_DEBIAN_PYTHON3 ${Python3_EXECUTABLE})
endif()
if(NOT CMAKE_CROSSCOMPILING AND TARGET stewartd AND TARGET stewart-drive-sim AND STEWART_DEBIAN_PYTHON3)
  add_test(NAME install.systemd
    COMMAND ${STEWART_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/systemd_units.py
      --build ${CMAKE_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/systemd --cpack ${CMAKE_CPACK_COMMAND} --timeout 540)
  set_tests_properties(install.systemd PROPERTIES
    LABELS "integration;slow"
    SKIP_RETURN_CODE 77
    TIMEOUT 600)
endif()
