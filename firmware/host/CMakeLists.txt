# The host interface (docs/host-protocol.md): wire format, replay window,
# receive-path filter, lock-free hand-over, setpoint interpolation (the pure
# core, stewart_host_core), and the HMAC-SHA256 (OpenSSL), socket and thread
# parts (stewart_host). The core builds everywhere; stewart_host needs
# libcrypto (Debian: libssl-dev), found with pkg-config.
add_library(stewart_host_core STATIC src/packet.cpp src/filter.cpp src/interpolator.cpp)
add_library(stewart::host_core ALIAS stewart_host_core)
target_include_directories(stewart_host_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_host_core PUBLIC stewart::runtime stewart::model stewart::trajectory)
stewart_warnings(stewart_host_core)

find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBCRYPTO QUIET IMPORTED_TARGET GLOBAL libcrypto>=3.0)
endif()
if(TARGET PkgConfig::LIBCRYPTO)
  add_library(stewart_host STATIC src/hmac.cpp src/host_interface.cpp)
  add_library(stewart::host ALIAS stewart_host)
  target_link_libraries(stewart_host PUBLIC stewart::host_core PkgConfig::LIBCRYPTO Threads::Threads)
  stewart_warnings(stewart_host)
elseif(CMAKE_CROSSCOMPILING)
  message(STATUS "host: libcrypto (OpenSSL >= 3) not found for ${CMAKE_SYSTEM_PROCESSOR}: building only stewart_host_core "
                 "(no HMAC, sockets or threads; their tests are left out)")
else()
  message(FATAL_ERROR "host: libcrypto (OpenSSL >= 3) not found by pkg-config; install libssl-dev (tools/packages.txt)")
endif()
