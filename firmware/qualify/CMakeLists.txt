# stewart-qualify: the objective tests of a motion base (frequency response,
# transport delay, turn-around, leg balance, repeatability) on the simulated
# plant or the CAN drives, through the host path, and their report. The library holds the
# session, the tests and the report (tests/qualify checks the goals); the
# program adds the command line.
# The host reference lives in stewart_host (with the sockets and HMAC).
if(NOT TARGET stewart_host)
  message(STATUS "qualify: no stewart_host (libcrypto) for this target: stewart-qualify is not built")
  return()
endif()
add_library(stewart_qualify STATIC src/bench.cpp src/qualify.cpp src/report.cpp)
add_library(stewart::qualify ALIAS stewart_qualify)
target_include_directories(stewart_qualify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_qualify PUBLIC stewart::daemon stewart::sim stewart::host)
stewart_warnings(stewart_qualify)

if(STEWART_BUILD_TOOLS)
  add_executable(stewart-qualify main.cpp)
  target_link_libraries(stewart-qualify PRIVATE stewart::qualify CLI11::CLI11)
  if(TARGET stewart_can_backend)
    target_link_libraries(stewart-qualify PRIVATE stewart::can_backend)
  endif()
  stewart_warnings(stewart-qualify)
endif()
