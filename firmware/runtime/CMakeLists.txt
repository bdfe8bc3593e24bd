# The firmware runtime (stewartd's library): state machine, loop, limits,
# watchdogs, log ring and writer, real-time setup, configuration.
# Sources are collected by area; each area's files are added below.
set(STEWART_RUNTIME_SOURCES src/names.cpp)
foreach(area log rt config core)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/sources.cmake AND NOT "runtime/${area}" IN_LIST STEWART_SKIP_DIRS)
    include(${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/sources.cmake)
  endif()
endforeach()
add_library(stewart_runtime STATIC ${STEWART_RUNTIME_SOURCES})
add_library(stewart::runtime ALIAS stewart_runtime)
target_include_directories(stewart_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_runtime PUBLIC stewart::model stewart::hal stewart::control stewart::trajectory stewart::sim Threads::Threads)
foreach(extra ${STEWART_RUNTIME_LINK})
  target_link_libraries(stewart_runtime PUBLIC ${extra})
endforeach()
stewart_warnings(stewart_runtime)
