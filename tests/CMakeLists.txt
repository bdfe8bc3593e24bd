# Unit and integration tests (GoogleTest), one folder per area, and the
# benchmarks (Google Benchmark) under bench/.
foreach(dir model estimation sim config trajectory control apps scenario runtime runtime_log runtime_rt runtime_config stewartd install
    can_transport canopen can_drives drive_sim can_loop vcan host sweep reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT "tests/${dir}" IN_LIST STEWART_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
if(STEWART_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
