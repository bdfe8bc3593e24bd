# CANopen (CiA 301) and CiA 402 frame codecs, state machines and the drive
# scaling: pure code,
# shared by the master (drivers/drives) and the simulated drives (sim_hal/drive_sim).
add_library(stewart_canopen STATIC src/canopen.cpp src/cia402.cpp src/scaling.cpp src/eds.cpp)
add_library(stewart::canopen ALIAS stewart_canopen)
target_include_directories(stewart_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Only the frame type of drivers/can (header); no transport.
target_include_directories(stewart_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../can/include)
stewart_warnings(stewart_canopen)

# EDS/DCF files are INI files: libinih (Debian's libinih-dev) parses them.
# The aarch64 cross build takes Debian's arm64 build of it, the multiarch
# package libinih-dev:arm64 (tools/deps adds the arm64 architecture to dpkg
# for it), and links its static library: the host's pkg-config would hand it
# the x86_64 one. Its header (/usr/include/ini.h, the same for every
# architecture) is on the cross compiler's search path already.
stewart_native_package(INIH inih)
if(INIH_USABLE)
  target_link_libraries(stewart_canopen PRIVATE PkgConfig::INIH)
elseif(CMAKE_CROSSCOMPILING AND STEWART_TARGET_MULTIARCH)
  find_library(INIH_TARGET_LIBRARY NAMES libinih.a PATHS /usr/lib/${STEWART_TARGET_MULTIARCH} NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  if(NOT INIH_TARGET_LIBRARY)
    message(FATAL_ERROR "libinih for ${STEWART_TARGET_MULTIARCH} (Debian package libinih-dev:arm64, multiarch) is required to read "
                        "drive profiles (EDS/DCF) on the cross build; tools/deps installs it "
                        "(dpkg --add-architecture arm64 && apt-get update && apt-get install libinih-dev:arm64)")
  endif()
  target_link_libraries(stewart_canopen PRIVATE ${INIH_TARGET_LIBRARY})
else()
  message(FATAL_ERROR "libinih (Debian package libinih-dev) is required to read drive profiles (EDS/DCF); tools/deps installs it")
endif()
