# Install/consumer proof for bioquad.  Run as a script:
#
#   cmake -DSOURCE_DIR=<bioquad src> -DBINARY_DIR=<scratch dir> \
#         -DGENERATOR=<cmake generator> -P tests/cmake/consumer_test.cmake
#
# Optional: -DCXX_COMPILER=<path> and -DMAKE_PROGRAM=<path> are forwarded
# as CMAKE_CXX_COMPILER / CMAKE_MAKE_PROGRAM to every nested configure.
#
# Steps:
#   (a) configure bioquad (tests/sim/examples OFF) into BINARY_DIR/bq-build
#   (b) install it into a fresh prefix BINARY_DIR/prefix
#   (c) configure + build tests/consumer against that prefix, run the app
#   (d) configure + build tests/consumer/subdir (add_subdirectory), run the app
cmake_minimum_required(VERSION 3.21)

foreach(var SOURCE_DIR BINARY_DIR GENERATOR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "consumer_test: -D${var}=... is required")
  endif()
endforeach()

get_filename_component(SOURCE_DIR "${SOURCE_DIR}" ABSOLUTE)
get_filename_component(BINARY_DIR "${BINARY_DIR}" ABSOLUTE)

set(config Release)
set(bq_build   "${BINARY_DIR}/bq-build")
set(prefix     "${BINARY_DIR}/prefix")
set(cons_build "${BINARY_DIR}/consumer-build")
set(sub_build  "${BINARY_DIR}/subdir-build")

set(common_args -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=${config})
if(DEFINED CXX_COMPILER AND NOT CXX_COMPILER STREQUAL "")
  list(APPEND common_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(DEFINED MAKE_PROGRAM AND NOT MAKE_PROGRAM STREQUAL "")
  list(APPEND common_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()

# Start from scratch every time: stale caches (e.g. from another generator)
# and a stale prefix would make the test meaningless.
file(REMOVE_RECURSE "${bq_build}" "${prefix}" "${cons_build}" "${sub_build}")
file(MAKE_DIRECTORY "${BINARY_DIR}")

function(run_step name)
  message(STATUS "consumer_test: ${name}")
  execute_process(COMMAND ${ARGN}
    RESULT_VARIABLE rc
    COMMAND_ECHO STDOUT)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer_test: step '${name}' failed (${rc})")
  endif()
endfunction()

# Runs the consumer's 'app' executable from a single- or multi-config tree.
function(run_app name build_dir)
  set(exe "")
  foreach(cand "${build_dir}/app" "${build_dir}/app.exe"
               "${build_dir}/${config}/app" "${build_dir}/${config}/app.exe")
    if(EXISTS "${cand}" AND NOT IS_DIRECTORY "${cand}")
      set(exe "${cand}")
      break()
    endif()
  endforeach()
  if(exe STREQUAL "")
    message(FATAL_ERROR "consumer_test: step '${name}' failed: no app executable in ${build_dir}")
  endif()
  run_step("${name}" "${exe}")
endfunction()

# (a) configure bioquad itself, nothing but the library + install rules
run_step("configure bioquad"
  "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${bq_build}" ${common_args}
    -DBIOQUAD_BUILD_TESTS=OFF
    -DBIOQUAD_BUILD_SIM=OFF
    -DBIOQUAD_BUILD_EXAMPLES=OFF
    -DBIOQUAD_BUILD_BENCHMARKS=OFF
    -DBIOQUAD_BUILD_PYTHON=OFF
    -DBIOQUAD_BUILD_FIRMWARE_TESTS=OFF
    -DBIOQUAD_CRAZYFLIE=OFF
    -DBIOQUAD_INSTALL=ON
    "-DCMAKE_INSTALL_PREFIX=${prefix}")
run_step("build bioquad"
  "${CMAKE_COMMAND}" --build "${bq_build}" --config ${config})

# (b) install into a fresh prefix
run_step("install bioquad"
  "${CMAKE_COMMAND}" --install "${bq_build}" --config ${config} --prefix "${prefix}")
file(GLOB_RECURSE installed_config "${prefix}/*/bioquadConfig.cmake")
if(NOT EXISTS "${prefix}/include/bioquad/bioquad.hpp" OR NOT installed_config)
  message(FATAL_ERROR "consumer_test: step 'install bioquad' failed: "
    "bioquad.hpp or bioquadConfig.cmake missing under ${prefix}")
endif()

# (c) find_package consumer against the installed prefix
run_step("configure find_package consumer"
  "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${cons_build}" ${common_args}
    "-DCMAKE_PREFIX_PATH=${prefix}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
# Make sure the package really came from our prefix, not from the system.
file(STRINGS "${cons_build}/CMakeCache.txt" found_dir REGEX "^bioquad_DIR:")
string(REGEX REPLACE "^bioquad_DIR:[^=]*=" "" found_dir "${found_dir}")
file(REAL_PATH "${prefix}" real_prefix)
file(REAL_PATH "${found_dir}" real_found_dir)
string(FIND "${real_found_dir}" "${real_prefix}/" pos)
if(NOT pos EQUAL 0)
  message(FATAL_ERROR "consumer_test: step 'configure find_package consumer' failed: "
    "bioquad found in '${found_dir}', expected under '${prefix}'")
endif()
run_step("build find_package consumer"
  "${CMAKE_COMMAND}" --build "${cons_build}" --config ${config})
run_app("run find_package consumer" "${cons_build}")

# (d) add_subdirectory consumer
run_step("configure add_subdirectory consumer"
  "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer/subdir" -B "${sub_build}" ${common_args}
    "-DBIOQUAD_SOURCE_DIR=${SOURCE_DIR}")
run_step("build add_subdirectory consumer"
  "${CMAKE_COMMAND}" --build "${sub_build}" --config ${config})
run_app("run add_subdirectory consumer" "${sub_build}")

message(STATUS "consumer_test: all steps passed")
