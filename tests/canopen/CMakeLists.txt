stewart_add_gtest(stewart_canopen_test SOURCES canopen_test.cpp cia402_test.cpp LIBS stewart::canopen LABELS unit)
