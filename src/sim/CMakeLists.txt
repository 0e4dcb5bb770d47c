# The simulator, in rooms (docs/architecture.md): each folder one CMake library, its public headers in
# <room>/include/bioquad/sim/ and its private ones beside its sources, each on the rooms above it only:
#   models     noise streams, sensor and turbulence models
#   scenario   the scenario, its schema tables, scenario files and their validation
#   flight     one flight: the simulator loop, CVODE and fixed-step integrators, safety limits, metrics
#   io         the CSV and its metadata, the summary JSON, output files replaced atomically
#   campaign   randomized flights across threads and shards, campaign files, rows files
#   front_end  what bioquad_sim, bioquad_campaign and Python share: overrides, outputs, exit statuses
#   batch      many drones per call in SIMD lanes
#   crazyflie  the Crazyflie firmware's controllers (GPL-3.0, built by cmake/crazyflie.cmake)
# bioquad_simcore is all of them but batch and crazyflie: what the apps link (bioquad_campaign also batch). The only bioquad code that
# allocates; firmware users of the header-only library never need it (or SUNDIALS, or toml++).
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


find_package(tomlplusplus CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)  # the JSON summary (Debian 12: nlohmann-json3-dev)
find_package(Threads REQUIRED)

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

# bioquad_sim_room(<room> SOURCES <files>... PUBLIC <libs>... PRIVATE <libs>...): the room's library,
# bioquad_sim_<room>; BIOQUAD_SIM_ROOMS lists them (the Python module builds them position-independent).
set(BIOQUAD_SIM_ROOMS "" CACHE INTERNAL "the simulator's room libraries")
function(bioquad_sim_room room)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(lib bioquad_sim_${room})
  add_library(${lib} STATIC ${arg_SOURCES})
  target_include_directories(${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(${lib} PUBLIC cxx_std_17)
  target_link_libraries(${lib} PUBLIC ${arg_PUBLIC} PRIVATE bioquad_warnings ${arg_PRIVATE})
  set(BIOQUAD_SIM_ROOMS ${BIOQUAD_SIM_ROOMS} ${lib} CACHE INTERNAL "the simulator's room libraries")
endfunction()

foreach(room models scenario flight io campaign front_end)
  add_subdirectory(${room})
endforeach()
add_library(bioquad_simcore INTERFACE)
target_link_libraries(bioquad_simcore INTERFACE bioquad_sim_front_end)
add_subdirectory(batch)
