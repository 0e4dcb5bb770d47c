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

find_package(tomlplusplus CONFIG REQUIRED)

include(scenario_sources.cmake)
add_library(bioquad_scenario STATIC ${BIOQUAD_SCENARIO_SOURCES})
target_include_directories(bioquad_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bioquad_scenario PUBLIC cxx_std_17)
target_link_libraries(bioquad_scenario PUBLIC bioquad::bioquad PRIVATE bioquad_warnings tomlplusplus::tomlplusplus)

add_library(bioquad_simcore STATIC
  csv.cpp
  metrics.cpp
  noise.cpp
  output.cpp
  serial_ops.cpp
  simulator.cpp
  summary.cpp)
# serial_ops.cpp reproduces SUNDIALS' vector arithmetic bit for bit: no fused multiply-add contraction.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(serial_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
target_include_directories(bioquad_simcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bioquad_simcore PUBLIC cxx_std_17)
target_link_libraries(bioquad_simcore
  PUBLIC bioquad::bioquad bioquad_scenario
  PRIVATE bioquad_warnings SUNDIALS::cvode SUNDIALS::nvecserial)
