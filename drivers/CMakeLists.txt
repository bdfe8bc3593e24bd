# The CAN servo-drive backend of the HAL:
#   can/      CAN frames and transports (SocketCAN, the user-space bus), stewart-can
#   canopen/  CANopen (CiA 301) and CiA 402 frame codecs, pure code
#   drives/   the CANopen master and CiA 402 drives as hal::Actuators
foreach(dir can canopen drives)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT "drivers/${dir}" IN_LIST STEWART_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
