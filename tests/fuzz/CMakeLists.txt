# The fuzzers (libFuzzer, Debian 12's clang-14): a CMake project of its own,
# so the firmware's libraries are compiled once more with the fuzzer's
# coverage instrumentation and ASan+UBSan, without touching the main build.
#
#   cmake -S tests/fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build/fuzz -j2
#   build/fuzz/bin/fuzz_canopen -max_total_time=20 CORPUS_COPY tests/fuzz/corpus/canopen
#
# tools/test --preset fuzz does exactly this for every target, each for a
# fixed time on a copy of its seed corpus (tests/fuzz/corpus/<target>/).
# The firmware tree is added EXCLUDE_FROM_ALL: only the libraries a fuzzer
# links are built. The input format of each target is at the top of its file.
cmake_minimum_required(VERSION 3.25)
project(stewart_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(found ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER})")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# -O1 -g (Debug, then -O1 below): Eigen-heavy firmware code under the
# sanitizers compiles about twice as fast as at -O2, and the parsers fuzz
# just as well.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Debug)
endif()

# Only the libraries: no tests, benchmarks or programs of the main project.
set(STEWART_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(STEWART_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(STEWART_BUILD_TOOLS OFF CACHE BOOL "" FORCE)

# Everything, firmware included, gets coverage edges and the sanitizers;
# only the fuzz targets link libFuzzer's main.
set(STEWART_FUZZ_SANITIZERS address,undefined)
add_compile_options(-O1 -fsanitize=fuzzer-no-link,${STEWART_FUZZ_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_link_options(-fsanitize=${STEWART_FUZZ_SANITIZERS})

# STEWART_WERROR (CI) applies to the fuzzers' own files only: the firmware is
# held to -Werror by the gcc presets, and clang warns about other things
# (e.g. -Wunused-private-field) that are not this build's business.
set(STEWART_FUZZ_WERROR ${STEWART_WERROR})
set(STEWART_WERROR OFF)  # a normal variable: the firmware's option() keeps it (CMP0077)
get_filename_component(STEWART_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
add_subdirectory(${STEWART_ROOT} stewart EXCLUDE_FROM_ALL)
set(STEWART_WERROR ${STEWART_FUZZ_WERROR})

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(STEWART_FUZZ_TARGETS "")
function(stewart_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  stewart_warnings(${name})
  set(STEWART_FUZZ_TARGETS ${STEWART_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

stewart_fuzzer(fuzz_canopen LIBS stewart::canopen)
stewart_fuzzer(fuzz_cia402 LIBS stewart::canopen)
stewart_fuzzer(fuzz_eds LIBS stewart::canopen)
stewart_fuzzer(fuzz_config LIBS stewart::daemon stewart::config stewart::sim_config)
# platform_file in an input resolves against the shipped config folder, so
# `platform_file = "platforms/reference.toml"` (the seed) loads the real file.
target_compile_definitions(fuzz_config PRIVATE STEWART_FUZZ_CONFIG_DIR="${STEWART_ROOT}/firmware/config")
stewart_fuzzer(fuzz_trajectory_csv LIBS stewart::trajectory stewart::model)
# The host setpoint-packet parser (firmware/host), when that folder is built.
if(TARGET stewart::host_core)
  stewart_fuzzer(fuzz_host_packet LIBS stewart::host_core)
endif()

# The list tools/test reads (one name per line).
string(REPLACE ";" "\n" _targets "${STEWART_FUZZ_TARGETS}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzz-targets.txt "${_targets}\n")
