# stewart_add_gtest(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l1 l2])
# Builds a GoogleTest binary and registers each test case with CTest. Test
# discovery runs at test time (PRE_TEST), so it works under the cross build's
# emulator too.
include(GoogleTest)
function(stewart_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/ helpers
  stewart_warnings(${name})
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  # Tests that depend on what an emulator cannot do (device ioctls) read
  # STEWART_UNDER_EMULATOR and skip with a printed reason.
  set(env "")
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    set(env ENVIRONMENT STEWART_UNDER_EMULATOR=1)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES LABELS "${labels}" ${env})
endfunction()
