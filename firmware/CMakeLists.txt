add_subdirectory(model)
# estimation before every folder that links it (sim_hal, drivers).
foreach(dir estimation config trajectory control runtime host apps stewartd stewartctl sweep)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT "firmware/${dir}" IN_LIST STEWART_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
