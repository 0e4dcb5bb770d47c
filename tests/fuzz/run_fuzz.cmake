# ctest "fuzz_scenario": builds tests/fuzz with clang (incrementally) and runs the libFuzzer target on a
# corpus seeded with examples/scenarios and the dumped built-ins, for a bounded time. Fails on any crash,
# sanitizer report, leak or timeout (libFuzzer then exits non-zero and leaves the input in WORK_DIR).
#
#   cmake -DCLANGXX=<clang++> -DSOURCE_DIR=<repo> -DWORK_DIR=<dir> -DGENERATOR=<gen> [-DMAKE_PROGRAM=<ninja>]
#         -DSIM=<bioquad_sim> -DSECONDS=<n> -P run_fuzz.cmake
cmake_minimum_required(VERSION 3.21)

foreach(var CLANGXX SOURCE_DIR WORK_DIR GENERATOR SIM SECONDS)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_fuzz: -D${var}=... is required")
  endif()
endforeach()

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run_fuzz: ${name} failed (${rc})")
  endif()
endfunction()

set(build "${WORK_DIR}/build")
set(args -S "${SOURCE_DIR}/tests/fuzz" -B "${build}" -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CLANGXX}")
if(DEFINED MAKE_PROGRAM AND NOT MAKE_PROGRAM STREQUAL "")
  list(APPEND args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
step("configure (clang, libFuzzer)" ${CMAKE_COMMAND} ${args})
step("build" ${CMAKE_COMMAND} --build "${build}")

# The seed corpus: every example file and both built-ins. New inputs libFuzzer finds accumulate here.
set(corpus "${WORK_DIR}/corpus")
file(MAKE_DIRECTORY "${corpus}")
file(GLOB examples "${SOURCE_DIR}/examples/scenarios/*.toml")
file(COPY ${examples} DESTINATION "${corpus}")
foreach(name undisturbed disturbed)
  step("dump ${name}" "${SIM}" --dump-scenario ${name} OUTPUT_FILE "${corpus}/builtin_${name}.toml")
endforeach()

# -timeout: one input may take at most 10 s; -rss_limit_mb: a leak or a blow-up fails the run.
execute_process(COMMAND "${build}/fuzz_scenario" -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048
                        -print_final_stats=1 "-artifact_prefix=${WORK_DIR}/" "${corpus}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCH "Done [0-9]+ runs in [0-9]+ second" done "${err}")
string(REGEX MATCH "stat::new_units_added: *[0-9]+" added "${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_fuzz: the fuzzer failed (${rc}); the input is in ${WORK_DIR}:\n${err}")
endif()
message(STATUS "run_fuzz: ${done}(s), no crash; ${added}")
