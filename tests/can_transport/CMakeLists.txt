# The CAN transports: the user-space bus (in one process), SocketCAN (the
# missing-CAN message here, a vcan0 round trip where STEWART_VCAN names one),
# the record and text formats, and stewart-can through the real binary.
stewart_add_gtest(stewart_can_transport_test
  SOURCES user_space_bus_test.cpp socketcan_test.cpp text_test.cpp
  LIBS stewart::can
  LABELS unit)
stewart_add_gtest(stewart_can_transport_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::can
  LABELS unit)
if(TARGET stewart-can)
  stewart_add_gtest(stewart_can_tool_test
    SOURCES stewart_can_tool_test.cpp
    LIBS stewart::can
    LABELS integration)
  target_compile_definitions(stewart_can_tool_test PRIVATE STEWART_CAN_TOOL="$<TARGET_FILE:stewart-can>")
  add_dependencies(stewart_can_tool_test stewart-can)  # the program it runs
endif()
