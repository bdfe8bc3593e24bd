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
