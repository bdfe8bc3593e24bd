# stewart-qualify: the sine fit on signals of known gain and phase, and the
# short qualification (stewart-qualify --quick: five frequencies per DOF,
# transport delay, turn-around, leg balance, repeatability; about 4 s of CPU)
# checked against the goals of issue 15 that it meets, through the library and
# through the program (its report and figures).
if(TARGET stewart_qualify)
  stewart_add_gtest(stewart_qualify_test
    SOURCES qualify_test.cpp
    LIBS stewart::qualify
    LABELS slow)
  target_compile_definitions(stewart_qualify_test PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/firmware/config")
endif()
if(TARGET stewart-qualify)
  stewart_test_selected(selected slow integration)
  if(selected)
    add_test(NAME qualify.quick_report
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:stewart-qualify> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick
              -P ${CMAKE_CURRENT_SOURCE_DIR}/quick_report.cmake)
    set_tests_properties(qualify.quick_report PROPERTIES LABELS "slow;integration" TIMEOUT 300)
    # The same on the CAN backend: stewart-drive-sim's six drives on the
    # user-space bus, in lockstep (can_qualify.py; about 20 s).
    if(TARGET stewart-drive-sim AND TARGET stewart_can_backend)
      find_package(Python3 COMPONENTS Interpreter)
      add_test(NAME qualify.can_udp
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/can_qualify.py --qualify $<TARGET_FILE:stewart-qualify>
                --drive-sim $<TARGET_FILE:stewart-drive-sim> --config-dir ${PROJECT_SOURCE_DIR}/firmware/config
                --out ${CMAKE_CURRENT_BINARY_DIR}/can_udp)
      # Two processes in lockstep take turns (about 0.8 of a core between them),
      # and lockstep does not depend on the wall clock: one processor slot.
      set_tests_properties(qualify.can_udp PROPERTIES LABELS "slow;integration;can" TIMEOUT 300)
    endif()
  endif()
endif()
