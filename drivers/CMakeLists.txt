# The CAN servo-drive backend of the HAL (STEWART_WITH_CAN):
#   can/      CAN frames and transports (SocketCAN, the user-space bus), stewart-can
#   canopen/  CANopen (CiA 301) and CiA 402 frame codecs, pure code
#   drives/   the CANopen master and CiA 402 drives as hal::Actuators, and [can]
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(drives)
add_subdirectory(gpio)
