stewart_add_gtest(stewart_runtime_test
  SOURCES runtime_test.cpp motion_test.cpp
  LIBS stewart::runtime)
stewart_add_gtest(stewart_runtime_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::runtime
  LABELS slow)
target_include_directories(stewart_runtime_alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
