# stewart_add_gtest(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l1 l2])
# Builds a GoogleTest binary and registers each test case with CTest. Test
# discovery runs at test time (PRE_TEST), so it works under the cross build's
# emulator too. Every label given is applied (default: unit).
#
# Test selection, for a build that runs only some of the tests (tools/test's
# asan and aarch64 stages; their presets set the same values):
#   STEWART_TEST_LABELS_EXCLUDE  a regex: tests with a label matching it are
#                                not registered (what ctest -LE leaves out)
#   STEWART_TEST_LABELS_INCLUDE  a regex: only tests with a label matching it
#                                are registered (what ctest -L keeps)
# Both empty (the default): every test. The target stewart-selected-tests
# builds every library of the project and every binary the registered tests
# run (stewart_add_selected_tests_target, called at the end of the top-level
# CMakeLists.txt); a stage that runs a subset builds only that.
include(GoogleTest)
set(STEWART_TEST_LABELS_EXCLUDE "" CACHE STRING
  "Regex: tests with a label matching it are not registered (as ctest -LE); empty: none left out")
set(STEWART_TEST_LABELS_INCLUDE "" CACHE STRING
  "Regex: only tests with a label matching it are registered (as ctest -L); empty: all")

# Sets ${out} to TRUE when a test with these labels is selected, with ctest's
# rules: -L keeps a test if one of its labels matches, -LE drops it if one of
# its labels matches (string(REGEX) and ctest use the same regex engine).
function(stewart_test_selected out)
  set(selected TRUE)
  if(NOT STEWART_TEST_LABELS_INCLUDE STREQUAL "")
    set(selected FALSE)
    foreach(l ${ARGN})
      if(l MATCHES "${STEWART_TEST_LABELS_INCLUDE}")
        set(selected TRUE)
      endif()
    endforeach()
  endif()
  if(selected AND NOT STEWART_TEST_LABELS_EXCLUDE STREQUAL "")
    foreach(l ${ARGN})
      if(l MATCHES "${STEWART_TEST_LABELS_EXCLUDE}")
        set(selected FALSE)
      endif()
    endforeach()
  endif()
  set(${out} ${selected} PARENT_SCOPE)
endfunction()

function(stewart_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/ helpers
  stewart_warnings(${name})
  set_property(TARGET ${name} PROPERTY STEWART_GTEST TRUE)
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  get_property(deferred DIRECTORY PROPERTY STEWART_PROGRAMS_CHECK_DEFERRED)
  if(NOT deferred)
    set_property(DIRECTORY PROPERTY STEWART_PROGRAMS_CHECK_DEFERRED TRUE)
    cmake_language(DEFER CALL _stewart_select_dir_programs)
  endif()
  stewart_test_selected(selected ${labels})
  if(NOT selected)
    # Not registered: a PRE_TEST binary that is not built would show up as a
    # <name>_NOT_BUILT test without labels, which -LE would run and fail.
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY STEWART_SELECTED_TARGETS ${name})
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

# The target stewart-selected-tests: every library of the project, every
# registered GoogleTest binary (with what it depends on, e.g. the program an
# integration test runs: add_dependencies in its folder), and, in a folder
# with GoogleTest binaries, the other programs defined there when one of the
# folder's add_test() tests is selected (e.g. stewart-latency-probe).
# tools/test also builds any other file of the build tree a selected test's
# command names, so a test whose program lives elsewhere still finds it.

# Run at the end of a folder that calls stewart_add_gtest (CMake 3.25 reads a
# test's properties only in the folder that added it).
function(_stewart_select_dir_programs)
  get_property(tests DIRECTORY PROPERTY TESTS)
  set(any_selected FALSE)
  foreach(t ${tests})
    get_test_property(${t} LABELS test_labels)
    if(NOT test_labels)
      set(test_labels "")
    endif()
    stewart_test_selected(selected ${test_labels})
    if(selected)
      set(any_selected TRUE)
    endif()
  endforeach()
  if(NOT any_selected)
    return()
  endif()
  get_property(targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    get_target_property(is_gtest ${t} STEWART_GTEST)
    if(type STREQUAL "EXECUTABLE" AND NOT is_gtest)
      set_property(GLOBAL APPEND PROPERTY STEWART_SELECTED_TARGETS ${t})
    endif()
  endforeach()
endfunction()

function(_stewart_collect_dirs dir out)
  set(dirs ${dir})
  get_property(subs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subs})
    _stewart_collect_dirs(${sub} sub_dirs)
    list(APPEND dirs ${sub_dirs})
  endforeach()
  set(${out} ${dirs} PARENT_SCOPE)
endfunction()

function(stewart_add_selected_tests_target)
  get_property(targets GLOBAL PROPERTY STEWART_SELECTED_TARGETS)
  _stewart_collect_dirs(${PROJECT_SOURCE_DIR} dirs)
  foreach(dir ${dirs})
    cmake_path(IS_PREFIX PROJECT_SOURCE_DIR "${dir}" NORMALIZE in_project)
    if(NOT in_project)
      continue()  # GoogleTest's own sources in the cross build
    endif()
    get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t ${dir_targets})
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "SHARED_LIBRARY")
        list(APPEND targets ${t})
      endif()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES targets)
  add_custom_target(stewart-selected-tests)
  if(targets)
    add_dependencies(stewart-selected-tests ${targets})
  endif()
  list(JOIN targets " " targets_text)
  message(STATUS "stewart-selected-tests: ${targets_text}")
endfunction()
