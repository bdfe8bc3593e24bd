# stewart_can: CAN frames and the two transports (SocketCAN, the user-space
# bus udp:PATH) behind one interface; stewart-can, the command-line tool to
# dump, send, generate frames and inject error frames on either.
add_library(stewart_can STATIC
  src/open_transport.cpp
  src/socketcan.cpp
  src/user_space_bus.cpp
  src/text.cpp)
add_library(stewart::can ALIAS stewart_can)
target_include_directories(stewart_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
stewart_warnings(stewart_can)

if(STEWART_BUILD_TOOLS)
  add_executable(stewart-can tools/stewart_can.cpp)
  target_link_libraries(stewart-can PRIVATE stewart::can CLI11::CLI11)
  stewart_warnings(stewart-can)
endif()
