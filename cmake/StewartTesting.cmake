# stewart_add_gtest(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l1 l2])
# Builds a GoogleTest binary and registers each test case with CTest. Test
# discovery runs at test time (PRE_TEST), so it works under the cross build's
# emulator too. Every label given is applied (default: unit).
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
  # gtest_discover_tests (CMake 3.25) flattens a list in PROPERTIES into
  # separate arguments of set_tests_properties, so `LABELS a b` would keep `a`
  # and turn `b` into a property name (swallowing what follows). The first
  # label goes in here; with more than one, a CTest include file that runs
  # after the discovered tests are defined sets the whole list on them.
  list(GET labels 0 first_label)
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    TEST_LIST ${name}_TESTS
    PROPERTIES LABELS ${first_label} ${env})
  list(LENGTH labels n_labels)
  if(n_labels GREATER 1)
    set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    file(WRITE ${labels_file}
      "# Written by stewart_add_gtest: all labels of ${name}'s tests.\n"
      "if(DEFINED ${name}_TESTS)\n"
      "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS [==[${labels}]==])\n"
      "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
  endif()
endfunction()
