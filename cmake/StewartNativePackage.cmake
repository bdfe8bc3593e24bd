# stewart_native_package(PREFIX MODULE): a Debian library found by
# pkg-config as the imported target PkgConfig::PREFIX, in a native build
# only: a cross build (aarch64) has no arm64 libraries, and the host's
# pkg-config would hand it the x86_64 ones. Sets PREFIX_USABLE to ON or OFF.
function(stewart_native_package prefix module)
  set(${prefix}_USABLE OFF PARENT_SCOPE)
  if(CMAKE_CROSSCOMPILING)
    return()
  endif()
  find_package(PkgConfig QUIET)
  if(NOT PkgConfig_FOUND)
    return()
  endif()
  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET GLOBAL ${module})
  if(TARGET PkgConfig::${prefix})
    set(${prefix}_USABLE ON PARENT_SCOPE)
    set(${prefix}_VERSION ${${prefix}_VERSION} PARENT_SCOPE)
  endif()
endfunction()

# stewart_multiarch_library(PREFIX NAME): in a cross build, Debian's
# multiarch build of libNAME for the target (e.g. libsystemd-dev:arm64, in
# /usr/lib/${STEWART_TARGET_MULTIARCH}; tools/packages.txt) as the imported
# target stewart_multiarch::PREFIX. Its shared dependencies live there too:
# the linker is told to look for them there (-rpath-link), and the test
# emulator's LD_LIBRARY_PATH (toolchains/aarch64-linux-gnu.cmake) has the
# folder after the cross root's own. Its headers are architecture-
# independent in /usr/include, which the cross compiler searches already.
# Sets PREFIX_MULTIARCH to ON or OFF.
function(stewart_multiarch_library prefix name)
  set(${prefix}_MULTIARCH OFF PARENT_SCOPE)
  if(NOT CMAKE_CROSSCOMPILING OR NOT STEWART_TARGET_MULTIARCH)
    return()
  endif()
  set(dir /usr/lib/${STEWART_TARGET_MULTIARCH})
  find_library(STEWART_MULTIARCH_${prefix} NAMES lib${name}.so PATHS ${dir} NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  if(NOT STEWART_MULTIARCH_${prefix})
    return()
  endif()
  if(NOT TARGET stewart_multiarch::${prefix})
    add_library(stewart_multiarch::${prefix} INTERFACE IMPORTED GLOBAL)
    set_target_properties(stewart_multiarch::${prefix} PROPERTIES
      INTERFACE_LINK_LIBRARIES ${STEWART_MULTIARCH_${prefix}}
      INTERFACE_LINK_OPTIONS "-Wl,-rpath-link,${dir}")
  endif()
  set(${prefix}_MULTIARCH ON PARENT_SCOPE)
endfunction()
