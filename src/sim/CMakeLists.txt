# bioquad_simcore: the CVODE hybrid simulator, CSV and summary writers, on bioquad_scenario (scenarios and
# their files). The only bioquad code that allocates; firmware users of the header-only library never
# need it (or SUNDIALS, or toml++).

find_package(SUNDIALS 6 CONFIG QUIET COMPONENTS cvode nvecserial)
if(NOT SUNDIALS_FOUND)
  # No CMake package config (e.g. a distribution that ships only the libraries): find them directly.
  find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h REQUIRED)
  foreach(component cvode nvecserial)
    find_library(SUNDIALS_${component}_LIBRARY sundials_${component} REQUIRED)
    add_library(SUNDIALS::${component} UNKNOWN IMPORTED)
    set_target_properties(SUNDIALS::${component} PROPERTIES
      IMPORTED_LOCATION ${SUNDIALS_${component}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${SUNDIALS_INCLUDE_DIR})
  endforeach()
endif()

# The SUNDIALS version, for the check below: the package config's, else sundials_config.h's.
if(NOT SUNDIALS_VERSION)
  find_file(SUNDIALS_CONFIG_HEADER sundials/sundials_config.h HINTS ${SUNDIALS_INCLUDE_DIR})
  if(SUNDIALS_CONFIG_HEADER)
    file(STRINGS ${SUNDIALS_CONFIG_HEADER} version_line REGEX "^#define SUNDIALS_VERSION \"[^\"]*\"")
    string(REGEX REPLACE ".*\"([^\"]*)\".*" "\\1" SUNDIALS_VERSION "${version_line}")
  endif()
endif()

# src/sim/serial_ops.cpp re-implements SUNDIALS 6.4.1's serial N_Vector arithmetic (Debian's library is
# built without optimisation; docs/benchmarks.md) and must give the same bits: it is only valid for that
# version. tests/sim/test_serial_ops.cpp checks the equivalence operation by operation.
option(BIOQUAD_SIM_COMPILED_NVECTOR_OPS
       "Use bioquad's compiled copy of SUNDIALS 6.4.1's serial N_Vector arithmetic (src/sim/serial_ops.cpp)" ON)
set(BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION 6.4.1)
if(BIOQUAD_SIM_COMPILED_NVECTOR_OPS AND NOT SUNDIALS_VERSION VERSION_EQUAL BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION)
  if(NOT SUNDIALS_VERSION)
    set(SUNDIALS_VERSION "unknown (no package config and no sundials_config.h found)")
  endif()
  message(FATAL_ERROR
    "bioquad: src/sim/serial_ops.cpp reproduces the serial N_Vector operations of SUNDIALS "
    "${BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION}, but SUNDIALS ${SUNDIALS_VERSION} was found. Configure with "
    "-DBIOQUAD_SIM_COMPILED_NVECTOR_OPS=OFF to use the library's own operations (slower with an unoptimised "
    "SUNDIALS build), or check serial_ops.cpp against nvector_serial.c of this version and update "
    "BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION.")
endif()
message(STATUS "bioquad: SUNDIALS ${SUNDIALS_VERSION}, compiled N_Vector operations ${BIOQUAD_SIM_COMPILED_NVECTOR_OPS}")

find_package(tomlplusplus CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)  # the JSON summary (Debian 12: nlohmann-json3-dev)

# The Python wheel (pyproject.toml) turns this on: SUNDIALS' static libraries linked in and toml++ compiled
# header-only, so the extension needs neither libsundials_* nor libtomlplusplus where it is installed. The
# same sources either way (the static and shared libraries are one SUNDIALS build; toml++'s header is the
# library's code), so the numbers do not change (python/tests/wheel_check.py compares with the CLI).
option(BIOQUAD_SIM_STATIC_DEPS "Link SUNDIALS statically and compile toml++ header-only (the self-contained wheel)" OFF)
set(bioquad_sundials_libs SUNDIALS::cvode SUNDIALS::nvecserial)
set(bioquad_toml_lib tomlplusplus::tomlplusplus)
if(BIOQUAD_SIM_STATIC_DEPS)
  set(bioquad_sundials_libs)
  foreach(component cvode nvecserial)
    if(TARGET SUNDIALS::${component}_static)
      list(APPEND bioquad_sundials_libs SUNDIALS::${component}_static)
    else()
      find_library(SUNDIALS_${component}_STATIC_LIBRARY libsundials_${component}.a REQUIRED)
      add_library(bioquad_sundials_${component}_static STATIC IMPORTED)
      set_target_properties(bioquad_sundials_${component}_static PROPERTIES
        IMPORTED_LOCATION ${SUNDIALS_${component}_STATIC_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${SUNDIALS_INCLUDE_DIR})
      list(APPEND bioquad_sundials_libs bioquad_sundials_${component}_static)
    endif()
  endforeach()
  get_target_property(bioquad_toml_includes tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  add_library(bioquad_toml_header_only INTERFACE)
  target_include_directories(bioquad_toml_header_only SYSTEM INTERFACE ${bioquad_toml_includes})
  target_compile_definitions(bioquad_toml_header_only INTERFACE TOML_HEADER_ONLY=1)
  set(bioquad_toml_lib bioquad_toml_header_only)
endif()

include(scenario_sources.cmake)
add_library(bioquad_scenario STATIC ${BIOQUAD_SCENARIO_SOURCES})
target_include_directories(bioquad_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bioquad_scenario PUBLIC cxx_std_17)
target_link_libraries(bioquad_scenario PUBLIC bioquad::bioquad PRIVATE bioquad_warnings ${bioquad_toml_lib})

find_package(Threads REQUIRED)

add_library(bioquad_simcore STATIC
  campaign.cpp
  campaign_file.cpp
  csv.cpp
  cvode_integrator.cpp
  cvode_stats.cpp
  escape.cpp
  front_end.cpp
  overrides.cpp
  rows_file.cpp
  metrics.cpp
  noise.cpp
  output.cpp
  runge_kutta.cpp
  safety_limits.cpp
  sensors.cpp
  simulator.cpp
  summary.cpp
  turbulence.cpp)
if(BIOQUAD_SIM_COMPILED_NVECTOR_OPS)
  target_sources(bioquad_simcore PRIVATE serial_ops.cpp)
  target_compile_definitions(bioquad_simcore PRIVATE BIOQUAD_SIM_COMPILED_NVECTOR_OPS=1)
endif()
# serial_ops.cpp reproduces SUNDIALS' vector arithmetic bit for bit: no fused multiply-add contraction.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(serial_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
target_include_directories(bioquad_simcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bioquad_simcore PUBLIC cxx_std_17)
target_link_libraries(bioquad_simcore
  PUBLIC bioquad::bioquad bioquad_scenario
  PRIVATE bioquad_warnings ${bioquad_sundials_libs} nlohmann_json::nlohmann_json ${bioquad_toml_lib}
          Threads::Threads)

# The batched engine (bioquad/sim/batch.hpp, docs/batch.md): lanes of drones, with the lane options
# (bioquad_lane_options: AVX2, no contraction) on its own sources only.
add_library(bioquad_batch STATIC batch/batch.cpp batch/batch_campaign.cpp)
target_link_libraries(bioquad_batch PUBLIC bioquad_simcore PRIVATE bioquad_warnings Threads::Threads)
bioquad_lane_options(bioquad_batch)
# Its throughput, for scripts/bench_batch.sh (not installed, not in ctest).
add_executable(bioquad_batch_bench batch/batch_bench.cpp)
target_link_libraries(bioquad_batch_bench PRIVATE bioquad_batch bioquad_warnings)
