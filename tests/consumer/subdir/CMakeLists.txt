# Outside project embedding bioquad with add_subdirectory().
# Configure with -DBIOQUAD_SOURCE_DIR=<path to the bioquad source tree>.
cmake_minimum_required(VERSION 3.21)
project(bioquad_subdir_consumer LANGUAGES CXX)

if(NOT BIOQUAD_SOURCE_DIR)
  message(FATAL_ERROR "Set -DBIOQUAD_SOURCE_DIR=<bioquad source dir>")
endif()

add_subdirectory(${BIOQUAD_SOURCE_DIR} bioquad)

# As a sub-project, bioquad must not build its tests/sim/examples nor add
# install rules by default.
foreach(opt BIOQUAD_BUILD_TESTS BIOQUAD_BUILD_SIM BIOQUAD_BUILD_EXAMPLES
            BIOQUAD_INSTALL BIOQUAD_WERROR)
  if(${opt})
    message(FATAL_ERROR "${opt} should default to OFF when bioquad is not top level")
  endif()
endforeach()

add_executable(app ${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp)
target_link_libraries(app PRIVATE bioquad::bioquad)
