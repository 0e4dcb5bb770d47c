# SPDX-License-Identifier: BSD-3-Clause (LICENSE)
cmake_minimum_required(VERSION 3.21)

project(bioquad VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only quadrotor control library")

# True when bioquad is the top-level project (not pulled in via
# add_subdirectory / FetchContent). Requires CMake >= 3.21.
set(bioquad_IS_TOP ${PROJECT_IS_TOP_LEVEL})

option(BIOQUAD_BUILD_TESTS    "Build the bioquad unit tests"               ${bioquad_IS_TOP})
option(BIOQUAD_BUILD_SIM      "Build the CVODE simulator and apps"         ${bioquad_IS_TOP})
option(BIOQUAD_BUILD_EXAMPLES "Build the examples"                         ${bioquad_IS_TOP})
# The measurement apps bioquad_cvode_bench and bioquad_integrator_bench (scripts/bench.sh, scripts/integrators.sh):
# ctest runs one smoke test of the first; the sanitizer build (CMakePresets.json, asan) leaves both out.
option(BIOQUAD_BUILD_MEASUREMENT_APPS "Build the measurement apps (bioquad_cvode_bench, bioquad_integrator_bench)" ${bioquad_IS_TOP})
option(BIOQUAD_INSTALL        "Generate install rules and package config"  ${bioquad_IS_TOP})
option(BIOQUAD_WERROR         "Treat warnings as errors in bioquad's own targets" ${bioquad_IS_TOP})
# Double on bioquad's own elementary functions as well (include/bioquad/elementary.hpp, docs/paper-notes.md C19):
# compiles every target of this build with BIOQUAD_ELEMENTARY_DOUBLE=1. Faster double, different last bits, so
# docs/results.md's rounding-sensitive figures move (docs/elementary-double.md, scripts/elementary_study.sh).
# Not exported: a project using the installed package sets the define itself.
option(BIOQUAD_ELEMENTARY_DOUBLE "Use bioquad's own sin/cos/atan2/phi1 in double too (results differ in the last bits)" OFF)
option(BIOQUAD_BUILD_FIRMWARE_TESTS "Build and run the Cortex-M4F firmware under QEMU in ctest (needs arm-none-eabi, qemu-system-arm)" ${bioquad_IS_TOP})
# The benchmark suite (bench/, docs/benchmarks.md): on by default when top-level and Google Benchmark is found.
set(bioquad_BENCHMARKS_DEFAULT OFF)
if(bioquad_IS_TOP)
  find_package(benchmark QUIET)
  set(bioquad_BENCHMARKS_DEFAULT ${benchmark_FOUND})
endif()
option(BIOQUAD_BUILD_BENCHMARKS "Build the Google Benchmark suite in bench/ (scripts/bench.sh)" ${bioquad_BENCHMARKS_DEFAULT})
# The Python package (python/, docs/python.md): the nanobind module on bioquad_simcore, the same targets the
# CLI links. On by default when top-level with the simulator and the Python found (the project's .venv
# first) has nanobind; pip (pyproject.toml, scikit-build-core) turns it on and builds only the module.
if(bioquad_IS_TOP AND NOT DEFINED Python_EXECUTABLE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python)
  # scripts/setup.sh's virtual environment: the Python the tests, the plots and the module use.
  set(Python_EXECUTABLE ${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH "Python interpreter")
endif()
if(DEFINED Python_EXECUTABLE AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${Python_EXECUTABLE} CACHE FILEPATH "Python 3 interpreter (the tests')")
endif()
set(bioquad_PYTHON_DEFAULT OFF)
if(bioquad_IS_TOP AND BIOQUAD_BUILD_SIM)
  find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    execute_process(COMMAND ${Python_EXECUTABLE} -m nanobind --cmake_dir RESULT_VARIABLE bioquad_nanobind_rc
                    OUTPUT_QUIET ERROR_QUIET)
    if(bioquad_nanobind_rc EQUAL 0)
      set(bioquad_PYTHON_DEFAULT ON)
    endif()
  endif()
endif()
option(BIOQUAD_BUILD_PYTHON "Build the Python module (python/; needs nanobind and the Python headers)" ${bioquad_PYTHON_DEFAULT})

if(bioquad_IS_TOP AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "bioquad: no build type given, defaulting to Release")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---------------------------------------------------------------------------
# The library (header-only)
# ---------------------------------------------------------------------------
add_library(bioquad INTERFACE)
add_library(bioquad::bioquad ALIAS bioquad)
target_compile_features(bioquad INTERFACE cxx_std_17)
target_include_directories(bioquad INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bioquad INTERFACE Eigen3::Eigen)

# ---------------------------------------------------------------------------
# Warning flags for bioquad's own executables/tests (never exported/installed)
# ---------------------------------------------------------------------------
add_library(bioquad_warnings INTERFACE)
if(MSVC)
  target_compile_options(bioquad_warnings INTERFACE /W4 /permissive-)
  if(BIOQUAD_WERROR)
    target_compile_options(bioquad_warnings INTERFACE /WX)
  endif()
else()
  target_compile_options(bioquad_warnings INTERFACE -Wall -Wextra -Wpedantic)
  if(BIOQUAD_WERROR)
    target_compile_options(bioquad_warnings INTERFACE -Werror)
  endif()
endif()

# Lanes (include/bioquad/lane.hpp, docs/batch.md): with BIOQUAD_LANE_AVX2 the batched engine's and its tests'
# sources get -mavx2 -mfma, one register for 4 doubles and products contracted into fused multiply-adds
# (off, the default: the same code in SSE2 halves, slower, and a binary that runs on any x86-64). A lane then
# rounds differently from the scalar code, within the bounds its tests check; Eigen keeps the 16-byte
# alignment of the other sources, so that every struct has one layout across the program.
option(BIOQUAD_LANE_AVX2 "Compile the batched engine (lanes of drones) with -mavx2 -mfma (its binaries need both)" OFF)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" bioquad_HAS_MAVX2)
function(bioquad_lane_options target)
  if(BIOQUAD_LANE_AVX2 AND bioquad_HAS_MAVX2)
    target_compile_options(${target} PRIVATE -mavx2 -mfma -ffp-contract=fast)
    target_compile_definitions(${target} PRIVATE EIGEN_MAX_STATIC_ALIGN_BYTES=16)
  endif()
endfunction()

if(BIOQUAD_ELEMENTARY_DOUBLE)
  # Directory scope: every bioquad target below (simulator, apps, tests, benchmarks, Python module), not the
  # exported bioquad::bioquad.
  add_compile_definitions(BIOQUAD_ELEMENTARY_DOUBLE=1)
endif()

# ---------------------------------------------------------------------------
# Install + package config
# ---------------------------------------------------------------------------
if(BIOQUAD_INSTALL)
  include(CMakePackageConfigHelpers)
  set(BIOQUAD_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/bioquad)

  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS bioquad EXPORT bioquadTargets)
  install(EXPORT bioquadTargets
    NAMESPACE bioquad::
    DESTINATION ${BIOQUAD_CMAKE_INSTALL_DIR})

  configure_package_config_file(
    ${CMAKE_CURRENT_SOURCE_DIR}/cmake/bioquadConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/bioquadConfig.cmake
    INSTALL_DESTINATION ${BIOQUAD_CMAKE_INSTALL_DIR})
  write_basic_package_version_file(
    ${CMAKE_CURRENT_BINARY_DIR}/bioquadConfigVersion.cmake
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
    ${CMAKE_CURRENT_BINARY_DIR}/bioquadConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/bioquadConfigVersion.cmake
    DESTINATION ${BIOQUAD_CMAKE_INSTALL_DIR})
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/bioquad)
endif()

# The Crazyflie firmware's sources, an optional build input (GPL-3.0, compiled in place; docs/crazyflie.md).
if(bioquad_IS_TOP)
  include(cmake/crazyflie.cmake)
endif()

# ---------------------------------------------------------------------------
# Sub-projects
# ---------------------------------------------------------------------------
if(BIOQUAD_BUILD_SIM)
  add_subdirectory(src/sim)
  add_subdirectory(apps)
endif()

if(BIOQUAD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(BIOQUAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Python package's tests run on the module this tree builds, or (BIOQUAD_PYTHON_TESTS_INSTALLED) on
# the package pip installed into the tests' Python: scripts/test.sh builds the package once, with pip.
option(BIOQUAD_PYTHON_TESTS_INSTALLED "Run the Python package's tests on the bioquad pip installed in the tests' Python (BIOQUAD_BUILD_PYTHON off)" OFF)
if(BIOQUAD_BUILD_PYTHON)
  if(NOT BIOQUAD_BUILD_SIM)
    message(FATAL_ERROR "bioquad: BIOQUAD_BUILD_PYTHON needs BIOQUAD_BUILD_SIM (the module wraps the simulator)")
  endif()
  if(BIOQUAD_PYTHON_TESTS_INSTALLED)
    message(FATAL_ERROR "bioquad: BIOQUAD_PYTHON_TESTS_INSTALLED tests the installed package: turn BIOQUAD_BUILD_PYTHON off")
  endif()
  add_subdirectory(python)  # after tests/: enable_testing() comes first
elseif(BIOQUAD_PYTHON_TESTS_INSTALLED AND BIOQUAD_BUILD_TESTS AND BIOQUAD_BUILD_SIM)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
  add_subdirectory(python/tests)
endif()

if(BIOQUAD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
