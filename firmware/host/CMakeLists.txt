# The host interface (docs/host-protocol.md): wire format, replay window,
# receive-path filter, lock-free hand-over, setpoint interpolation (the pure
# core, stewart_host_core), and the HMAC-SHA256 (OpenSSL), socket and thread
# parts (stewart_host). The core builds everywhere; stewart_host needs
# libcrypto (Debian: libssl-dev), found with pkg-config.
add_library(stewart_host_core STATIC src/packet.cpp src/filter.cpp src/interpolator.cpp src/moog.cpp src/moog_filter.cpp src/output_string.cpp src/string_filter.cpp)
add_library(stewart::host_core ALIAS stewart_host_core)
target_include_directories(stewart_host_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_host_core PUBLIC stewart::runtime stewart::model stewart::trajectory stewart::cueing)
stewart_warnings(stewart_host_core)

# Native: pkg-config. Cross: host pkg-config would hand over the build
# machine's library, so the target root is searched directly (find_* obey
# CMAKE_FIND_ROOT_PATH); Debian's libssl-dev:arm64 would land there.
set(_stewart_crypto "")
if(NOT CMAKE_CROSSCOMPILING)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(LIBCRYPTO QUIET IMPORTED_TARGET GLOBAL libcrypto>=3.0)
    if(TARGET PkgConfig::LIBCRYPTO)
      set(_stewart_crypto PkgConfig::LIBCRYPTO)
    endif()
  endif()
else()
  find_path(STEWART_OPENSSL_INCLUDE openssl/core_names.h)
  find_library(STEWART_LIBCRYPTO crypto)
  if(STEWART_OPENSSL_INCLUDE AND STEWART_LIBCRYPTO)
    add_library(stewart_libcrypto INTERFACE)
    target_include_directories(stewart_libcrypto INTERFACE ${STEWART_OPENSSL_INCLUDE})
    target_link_libraries(stewart_libcrypto INTERFACE ${STEWART_LIBCRYPTO})
    set(_stewart_crypto stewart_libcrypto)
  else()
    # Debian's arm64 build, multiarch (libssl-dev:arm64, tools/packages.txt).
    stewart_multiarch_library(CRYPTO crypto)
    if(CRYPTO_MULTIARCH)
      set(_stewart_crypto stewart_multiarch::CRYPTO)
    endif()
  endif()
endif()
if(_stewart_crypto)
  add_library(stewart_host STATIC src/hmac.cpp src/host_interface.cpp)
  add_library(stewart::host ALIAS stewart_host)
  target_link_libraries(stewart_host PUBLIC stewart::host_core ${_stewart_crypto} Threads::Threads)
  stewart_warnings(stewart_host)
elseif(CMAKE_CROSSCOMPILING)
  message(STATUS "host: libcrypto (OpenSSL >= 3) not found for ${CMAKE_SYSTEM_PROCESSOR}: building only stewart_host_core "
                 "(no HMAC, sockets or threads; their tests are left out)")
else()
  message(FATAL_ERROR "host: libcrypto (OpenSSL >= 3) not found by pkg-config; install libssl-dev (tools/packages.txt)")
endif()
