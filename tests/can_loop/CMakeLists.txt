# The CAN closed loop through the real programs, and the bus-trace checker.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_FOUND)
  message(STATUS "tests/can_loop: no python3; the CAN closed-loop tests are not registered")
  return()
endif()

add_test(NAME can_loop.trace_check COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/trace_check_test.py)
set_tests_properties(can_loop.trace_check PROPERTIES LABELS "unit" TIMEOUT 60)

if(TARGET stewartd AND TARGET stewart-drive-sim)
  # stewartd (CAN backend, lockstep on the SYNCs) and stewart-drive-sim on the
  # user-space bus track the paper trajectory; the direct sim backend with the
  # same one-cycle delay runs next to it; CAN within 1.5x of it.
  add_test(NAME can_loop.paper_udp
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/paper_udp --speed max --compare-sim --ratio 1.5)
  set_tests_properties(can_loop.paper_udp PROPERTIES LABELS "integration;can" TIMEOUT 300)
endif()
