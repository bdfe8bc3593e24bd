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
# The aarch64 cross build has no arm64 libinih (host pkg-config would hand it
# the x86_64 one): there parse_eds() says that it reads none.
stewart_native_package(INIH inih)
if(INIH_USABLE)
  target_link_libraries(stewart_canopen PRIVATE PkgConfig::INIH)
  target_compile_definitions(stewart_canopen PUBLIC STEWART_HAVE_INIH=1)
elseif(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "libinih (Debian package libinih-dev) is required to read drive profiles (EDS/DCF); tools/deps installs it")
endif()
