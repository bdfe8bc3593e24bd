# stewartd, the composition root: stewart_daemon joins the runtime and the
# backends this build links (the configuration of both from one file, the
# backend registry by [backend] type); stewartd, the program; its packaging.
add_library(stewart_daemon STATIC src/daemon_config.cpp)
add_library(stewart::daemon ALIAS stewart_daemon)
target_include_directories(stewart_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_daemon PUBLIC stewart::runtime stewart::sim_config)
if(STEWART_WITH_CAN)
  target_link_libraries(stewart_daemon PUBLIC stewart::can_config)
  target_compile_definitions(stewart_daemon PUBLIC STEWART_WITH_CAN=1)
endif()
stewart_warnings(stewart_daemon)
if(STEWART_WITH_CAN)
  # The CAN backend (the master, its six drives, the loop's clock): stewartd's,
  # and stewart-qualify's on the CAN backend.
  add_library(stewart_can_backend STATIC src/can_backend.cpp)
  add_library(stewart::can_backend ALIAS stewart_can_backend)
  target_link_libraries(stewart_can_backend PUBLIC stewart::daemon stewart::drives stewart::can)
  stewart_warnings(stewart_can_backend)
endif()

if(STEWART_BUILD_TOOLS)
  add_executable(stewartd main.cpp host_link.cpp injection.cpp drive_record.cpp brake_test_window.cpp)
  target_link_libraries(stewartd PRIVATE stewart::daemon stewart::sim stewart::host CLI11::CLI11)
  if(STEWART_WITH_CAN)
    target_sources(stewartd PRIVATE zero_calibration.cpp homing.cpp)
    target_link_libraries(stewartd PRIVATE stewart::can_backend stewart::gpio)
  endif()
  stewart_warnings(stewartd)
endif()
# Its packaging (every role's) is included by the top-level CMakeLists.txt
# once every program is defined: packaging/install.cmake.
