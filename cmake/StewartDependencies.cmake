# Third-party dependencies, all from Debian 12 packages (tools/deps installs them).
#
# Native builds use the packages' own CMake configs. The aarch64 cross build
# (toolchains/aarch64-linux-gnu.cmake) cannot: those configs and headers live
# in the host's /usr, which the cross compiler must not search wholesale (it
# would pick up x86_64 glibc headers). So under CMAKE_CROSSCOMPILING the
# header-only libraries are reached through a folder of symlinks in the build
# tree, and GoogleTest is compiled from the sources libgtest-dev ships; the
# targets have the same names either way, so no other CMake file changes.

if(NOT CMAKE_CROSSCOMPILING)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(Threads REQUIRED)

  find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)

  if(STEWART_BUILD_TOOLS)
    find_package(CLI11 2.1 REQUIRED)
  endif()
  if(STEWART_BUILD_TESTS)
    find_package(GTest 1.12 REQUIRED)
  endif()
  if(STEWART_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
else()
  find_package(Threads REQUIRED)

  set(STEWART_HOST_INCLUDE_DIR /usr/include CACHE PATH
    "Host include dir holding the header-only dependencies for the cross build")
  set(STEWART_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH
    "GoogleTest sources (Debian libgtest-dev) compiled for the cross build")

  # Only these folders become visible to the cross compiler.
  set(_stewart_shim ${CMAKE_BINARY_DIR}/_deps/host-headers)
  file(MAKE_DIRECTORY ${_stewart_shim})
  function(_stewart_link_host_header src dst package)
    if(NOT EXISTS ${STEWART_HOST_INCLUDE_DIR}/${src})
      message(FATAL_ERROR
        "Cross build: ${STEWART_HOST_INCLUDE_DIR}/${src} not found; "
        "install the Debian package ${package} (tools/deps does it).")
    endif()
    file(CREATE_LINK ${STEWART_HOST_INCLUDE_DIR}/${src} ${_stewart_shim}/${dst} SYMBOLIC)
  endfunction()

  _stewart_link_host_header(eigen3/Eigen Eigen libeigen3-dev)
  _stewart_link_host_header(eigen3/unsupported unsupported libeigen3-dev)
  file(STRINGS ${STEWART_HOST_INCLUDE_DIR}/eigen3/Eigen/src/Core/util/Macros.h _eigen_ver
    REGEX "#define EIGEN_(WORLD|MAJOR)_VERSION [0-9]+")
  string(REGEX REPLACE ".*WORLD_VERSION ([0-9]+).*MAJOR_VERSION ([0-9]+).*" "\\1.\\2"
    _eigen_ver "${_eigen_ver}")
  if(_eigen_ver VERSION_LESS 3.4)
    message(FATAL_ERROR "Cross build: Eigen ${_eigen_ver} found, 3.4 or newer required.")
  endif()
  # Imported targets get their include dirs as -isystem, so warnings from
  # Eigen do not trip STEWART_WERROR, as with the native Eigen3 config.
  add_library(Eigen3::Eigen INTERFACE IMPORTED GLOBAL)
  set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_stewart_shim})

  _stewart_link_host_header(toml++ toml++ libtomlplusplus-dev)
  set(TOMLPP_INCLUDE_DIR ${_stewart_shim})

  if(STEWART_BUILD_TOOLS)
    _stewart_link_host_header(CLI CLI libcli11-dev)
    add_library(CLI11::CLI11 INTERFACE IMPORTED GLOBAL)
    set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_stewart_shim})
  endif()

  if(STEWART_BUILD_TESTS)
    if(NOT EXISTS ${STEWART_GTEST_SOURCE_DIR}/CMakeLists.txt)
      message(FATAL_ERROR
        "Cross build: GoogleTest sources not found in ${STEWART_GTEST_SOURCE_DIR}; "
        "install the Debian packages libgtest-dev and libgmock-dev (tools/deps does it).")
    endif()
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
    # EXCLUDE_FROM_ALL: only the gtest libraries a test links get built.
    add_subdirectory(${STEWART_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/_deps/googletest
      EXCLUDE_FROM_ALL SYSTEM)
    # The names FindGTest/GTestConfig give; googletest itself defines some
    # of them (1.12: the gmock ones), so only the missing ones are added.
    foreach(lib gtest gtest_main gmock gmock_main)
      if(NOT TARGET GTest::${lib})
        add_library(GTest::${lib} ALIAS ${lib})
      endif()
    endforeach()
  endif()

  if(STEWART_BUILD_BENCHMARKS)
    message(FATAL_ERROR
      "Cross build: Google Benchmark has no aarch64 build here; "
      "configure with -DSTEWART_BUILD_BENCHMARKS=OFF (the aarch64 preset does).")
  endif()
endif()

# toml++ is used header-only (one translation unit, firmware/config/src/reader.cpp),
# so the cross build needs only its headers. With exceptions: reader.cpp turns
# toml++'s internal checks into exceptions it catches (see there).
add_library(stewart_tomlpp INTERFACE)
target_include_directories(stewart_tomlpp SYSTEM INTERFACE ${TOMLPP_INCLUDE_DIR})
target_compile_definitions(stewart_tomlpp INTERFACE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=1)
