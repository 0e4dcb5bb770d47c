# The libFuzzer target for the scenario loader (ctest fuzz_scenario_build, run_fuzz.cmake). A project of
# its own because it needs clang (-fsanitize=fuzzer) while the rest of bioquad builds with any compiler.
# toml++ is compiled in header-only mode here, so the parser is instrumented too.
cmake_minimum_required(VERSION 3.21)
project(bioquad_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "bioquad_fuzz: libFuzzer needs clang, not ${CMAKE_CXX_COMPILER_ID}")
endif()
set(BIOQUAD_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. CACHE PATH "the bioquad repository")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

include(${BIOQUAD_SOURCE_DIR}/src/sim/scenario/sources.cmake)
list(TRANSFORM BIOQUAD_SCENARIO_SOURCES PREPEND ${BIOQUAD_SOURCE_DIR}/src/sim/scenario/)
add_executable(fuzz_scenario fuzz_scenario.cpp ${BIOQUAD_SCENARIO_SOURCES})
target_compile_features(fuzz_scenario PRIVATE cxx_std_17)
target_include_directories(fuzz_scenario PRIVATE ${BIOQUAD_SOURCE_DIR}/include
                           ${BIOQUAD_SOURCE_DIR}/src/sim/models/include ${BIOQUAD_SOURCE_DIR}/src/sim/scenario/include)
target_link_libraries(fuzz_scenario PRIVATE Eigen3::Eigen)
set(sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_compile_options(fuzz_scenario PRIVATE ${sanitizers} -g -O1 -fno-omit-frame-pointer -Wall -Wextra -Wpedantic -Werror
                       -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_as_packaged.hpp)
target_link_options(fuzz_scenario PRIVATE ${sanitizers})
