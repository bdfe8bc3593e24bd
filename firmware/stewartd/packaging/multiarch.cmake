# CPack post-build script (CPACK_POST_BUILD_SCRIPTS, install.cmake): marks
# stewart-motion-base-common "Multi-Arch: foreign", which CMake 3.25's DEB
# generator cannot write. Its files (platform descriptions, drive profiles,
# the service user, a unit) serve programs of every architecture, so the
# arm64 packages' Depends on it is met by the one arch-all package, also on
# an amd64 machine with arm64 added to dpkg (install.deb_arm64 resolves them
# there). The package is unpacked with dpkg-deb -R, the field added before
# Description, and rebuilt in place.
foreach(deb ${CPACK_PACKAGE_FILES})
  get_filename_component(name ${deb} NAME)
  if(NOT name MATCHES "^stewart-motion-base-common_.*\\.deb$")
    continue()
  endif()
  set(tmp ${deb}.multiarch)
  file(REMOVE_RECURSE ${tmp})
  execute_process(COMMAND dpkg-deb -R ${deb} ${tmp} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "multiarch.cmake: dpkg-deb -R ${deb} failed: ${err}")
  endif()
  file(READ ${tmp}/DEBIAN/control control)
  if(NOT control MATCHES "\nMulti-Arch:")
    string(REPLACE "\nDescription:" "\nMulti-Arch: foreign\nDescription:" control "${control}")
    file(WRITE ${tmp}/DEBIAN/control "${control}")
  endif()
  execute_process(COMMAND dpkg-deb --root-owner-group -b ${tmp} ${deb} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  file(REMOVE_RECURSE ${tmp})
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "multiarch.cmake: dpkg-deb -b ${deb} failed: ${err}")
  endif()
  message(STATUS "multiarch.cmake: ${name}: Multi-Arch: foreign")
endforeach()
