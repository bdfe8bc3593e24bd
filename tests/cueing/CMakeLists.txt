# Tests of the on-board motion cueing (firmware/cueing): the washout against
# its transfer functions, the tilt limits, the envelope scaling, [washout].
stewart_add_gtest(stewart_cueing_test
  SOURCES washout_test.cpp
  LIBS stewart::cueing stewart::model stewart::config)

# Separate binary: it replaces the global operator new to count allocations.
stewart_add_gtest(stewart_cueing_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::cueing stewart::model)

# stewart-washout through the real program: its CSVs and figures, the felt
# specific force against the scaled command (washout_figures_test.py). ~1 s.
find_package(Python3 COMPONENTS Interpreter)
if(STEWART_BUILD_TOOLS AND Python3_FOUND)
  add_test(NAME cueing.washout_figures
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/washout_figures_test.py
      --washout $<TARGET_FILE:stewart-washout> --out ${CMAKE_CURRENT_BINARY_DIR}/washout_figures)
  set_tests_properties(cueing.washout_figures PROPERTIES LABELS "integration" TIMEOUT 120)
endif()
