find_package(GTest 1.10 REQUIRED)
include(GoogleTest)

# The typed tests run over float and double (tests/scalars.hpp); the sanitizer build (CMakePresets.json
# "asan") runs them in double only, which halves its compile time; the release build runs both.
option(BIOQUAD_TEST_DOUBLE_ONLY "Typed tests in double only (tests/scalars.hpp)" OFF)

# The unit tests that fly no closed loop (marked UNIT) run in about a second at any optimisation level: the
# sanitizer build compiles them with these flags (-O0, a third faster to compile than its -O1).
set(BIOQUAD_UNIT_TEST_FLAGS "" CACHE STRING "Extra compile flags of the UNIT tests (the asan preset: -O0)")
separate_arguments(bioquad_unit_test_flags UNIX_COMMAND "${BIOQUAD_UNIT_TEST_FLAGS}")

# One executable per area; every test case registered with ctest.
function(bioquad_add_test name)
  cmake_parse_arguments(arg "UNIT" "" "" ${ARGN})
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE bioquad::bioquad bioquad_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(BIOQUAD_TEST_DOUBLE_ONLY)
    target_compile_definitions(${name} PRIVATE BIOQUAD_TEST_DOUBLE_ONLY=1)
  endif()
  if(arg_UNIT)
    target_compile_options(${name} PRIVATE ${bioquad_unit_test_flags})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

bioquad_add_test(test_shunting UNIT test_shunting.cpp)
bioquad_add_test(test_elementary UNIT test_elementary.cpp)
# Which functions elementary::chosen gives double: the build's setting (the option BIOQUAD_ELEMENTARY_DOUBLE),
# and once more with the define set, so both choices are checked in every build (docs/paper-notes.md C19).
bioquad_add_test(test_elementary_choice UNIT test_elementary_choice.cpp)
if(BIOQUAD_ELEMENTARY_DOUBLE)
  target_compile_definitions(test_elementary_choice PRIVATE BIOQUAD_TEST_EXPECT_OWN_DOUBLE=1)
else()
  target_compile_definitions(test_elementary_choice PRIVATE BIOQUAD_TEST_EXPECT_OWN_DOUBLE=0)
endif()
add_executable(test_elementary_choice_own test_elementary_choice.cpp)
target_link_libraries(test_elementary_choice_own PRIVATE bioquad::bioquad bioquad_warnings GTest::gtest GTest::gtest_main)
target_compile_definitions(test_elementary_choice_own PRIVATE BIOQUAD_ELEMENTARY_DOUBLE=1 BIOQUAD_TEST_EXPECT_OWN_DOUBLE=1)
gtest_discover_tests(test_elementary_choice_own TEST_PREFIX "own." DISCOVERY_TIMEOUT 60)
bioquad_add_test(test_plant UNIT test_plant.cpp)
bioquad_add_test(test_mixer UNIT test_mixer.cpp)
bioquad_add_test(test_controllers test_controllers.cpp)
bioquad_add_test(test_hand_filters UNIT test_hand_filters.cpp)
bioquad_add_test(test_hand_rate UNIT test_hand_rate.cpp)
bioquad_add_test(test_hand_computed UNIT test_hand_computed.cpp)
# Float against double: nothing to test in a double-only build.
if(NOT BIOQUAD_TEST_DOUBLE_ONLY)
  bioquad_add_test(test_float_smoothness test_float_smoothness.cpp)
endif()
bioquad_add_test(test_geometric_control UNIT test_geometric_control.cpp)
bioquad_add_test(test_px4_control UNIT test_px4_control.cpp)
bioquad_add_test(test_bio_integral_control UNIT test_bio_integral_control.cpp)
bioquad_add_test(test_indi test_indi.cpp)
bioquad_add_test(test_cascade test_cascade.cpp)
# Lanes (lane.hpp, lane_pair.hpp): N drones in one register; AVX2 where the compiler has it.
bioquad_add_test(test_lane test_lane.cpp)
bioquad_lane_options(test_lane)
bioquad_add_test(test_aero UNIT test_aero.cpp)
bioquad_add_test(test_estimator UNIT test_estimator.cpp)
bioquad_add_test(test_no_heap UNIT test_no_heap.cpp)
# The flight-controller interface, with a translation unit in plain C (C99) that drives it.
enable_language(C)
bioquad_add_test(test_flight_controller UNIT test_flight_controller.cpp flight_controller_c.c)
set_source_files_properties(flight_controller_c.c PROPERTIES COMPILE_OPTIONS "-std=c99")
target_link_options(test_no_heap PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)

# The firmware configuration: float, no exceptions, no RTTI, EIGEN_NO_MALLOC; runs a full cascade step.
add_executable(test_firmware_config firmware/firmware_config.cpp)
target_link_libraries(test_firmware_config PRIVATE bioquad::bioquad bioquad_warnings)
target_compile_options(test_firmware_config PRIVATE -fno-exceptions -fno-rtti ${bioquad_unit_test_flags})
add_test(NAME firmware_config COMMAND test_firmware_config)
set_tests_properties(firmware_config PROPERTIES COST 22)  # started early: tests/sim/CMakeLists.txt, COST

# The tree is formatted with its .clang-format (scripts/format.sh; clang-format 14, which scripts/setup.sh
# --test installs; skipped where it is missing). Reads sources only: not run again under asan.
add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(format_check PROPERTIES SKIP_RETURN_CODE 77 LABELS "no_asan")

# The installed package and add_subdirectory() both work for an outside project.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/consumer_test.cmake)
# A Release build of its own, with none of this build's flags: not run again under the asan preset.
set_tests_properties(install_consumer PROPERTIES LABELS "no_asan")

# The example flies its step and checks its own result.
if(TARGET bioquad_example_hover)
  add_test(NAME example_hover COMMAND bioquad_example_hover)
endif()

if(BIOQUAD_BUILD_SIM)
  add_subdirectory(sim)
endif()

# The Crazyflie 2.1: its vehicle and scenarios, and with the firmware's sources its controllers
# (cmake/crazyflie.cmake, docs/crazyflie.md).
if(BIOQUAD_BUILD_SIM)
  add_subdirectory(crazyflie)
endif()

# The firmware on a Cortex-M4F under QEMU: build, float-vs-double replay, cost per step (docs/firmware.md).
if(BIOQUAD_BUILD_FIRMWARE_TESTS)
  add_subdirectory(firmware_qemu)
endif()

# Mutation testing (scripts/mutate.py, docs/testing.md): the catalogue's fixed quick subset, each mutant
# built in a copy of the tree and run against the tests that should kill it. The whole catalogue is
# scripts/mutate.sh. Builds host code only: not run again under the asan preset.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND Python3_VERSION VERSION_GREATER_EQUAL 3.11)
  add_test(NAME mutation_quick
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/mutate.py --quick --parallel 1
                   --work ${CMAKE_CURRENT_BINARY_DIR}/mutation)
  set_tests_properties(mutation_quick PROPERTIES TIMEOUT 1800 LABELS "mutation;no_asan" COST 47)
  # Every anchor of the catalogue still matches exactly once (no build: a header change that moves one fails here).
  add_test(NAME mutation_catalogue COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/mutate.py --check)
  set_tests_properties(mutation_catalogue PROPERTIES LABELS "mutation")
endif()
