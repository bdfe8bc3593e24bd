# stewartctl: the host-side client of stewartd's host interface (commands,
# trajectory streaming, live status, hostile-packet generator for tests).
if(STEWART_BUILD_TOOLS AND TARGET stewart_host)
  add_executable(stewartctl stewartctl.cpp moog_host.cpp string_host.cpp host_trajectory.cpp)
  target_link_libraries(stewartctl PRIVATE stewart::host stewart::daemon stewart::trajectory stewart::cueing CLI11::CLI11)
  stewart_warnings(stewartctl)
endif()
