# The Crazyflie tests (docs/crazyflie.md). The vehicle, preset and scenarios need no firmware; the rest is on
# when cmake/crazyflie.cmake found the firmware's sources.
bioquad_add_test(test_crazyflie_scenarios test_crazyflie_scenarios.cpp)
target_link_libraries(test_crazyflie_scenarios PRIVATE bioquad_simcore)

# bioquad_sim with a Crazyflie controller's name: without the firmware, one line saying how to build it in;
# with it, cf-mellinger and cf-oot-bbi-fbsmc fly crazyflie_helix and track it (test_crazyflie_cli.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_EXECUTABLE)
  if(bioquad_CRAZYFLIE_ENABLED)
    set(bioquad_cf_cli_mode firmware)
  else()
    set(bioquad_cf_cli_mode no-firmware)
  endif()
  add_test(NAME crazyflie_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_crazyflie_cli.py ${bioquad_cf_cli_mode}
                   $<TARGET_FILE:bioquad_sim>)
  set_tests_properties(crazyflie_cli PROPERTIES LABELS "crazyflie")
endif()

if(NOT bioquad_CRAZYFLIE_ENABLED)
  return()
endif()

# GPL-3.0 from here on: the targets link bioquad_cf_firmware, the firmware's own code; they are combined works
# under the GPL-3.0 and are not installed. bioquad's sources in this folder keep bioquad's licence.

# The firmware's own Python tests of its controllers and power distribution, against a SWIG build of the same
# sources bioquad's driver flies (the firmware's bindings/ and cffirmware_setup.py build them this way).
find_package(SWIG 4.0 COMPONENTS python)
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(bioquad_cf_pytest_ok OFF)
if(SWIG_FOUND AND Python_FOUND)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE bioquad_cf_pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(bioquad_cf_pytest_rc EQUAL 0)
    set(bioquad_cf_pytest_ok ON)
  endif()
endif()
if(NOT bioquad_cf_pytest_ok)
  message(STATUS "bioquad: the Crazyflie firmware's own Python tests skipped: they need SWIG, the Python headers and pytest (scripts/setup.sh --test)")
else()
  include(UseSWIG)
  set(bioquad_cf_py_dir ${CMAKE_CURRENT_BINARY_DIR}/cffirmware)
  set_property(SOURCE cffirmware.i PROPERTY USE_TARGET_INCLUDE_DIRECTORIES ON)
  swig_add_library(bioquad_cffirmware TYPE MODULE LANGUAGE python SOURCES cffirmware.i
                   OUTPUT_DIR ${bioquad_cf_py_dir} OUTFILE_DIR ${CMAKE_CURRENT_BINARY_DIR}/swig)
  set_target_properties(bioquad_cffirmware PROPERTIES OUTPUT_NAME _cffirmware PREFIX ""
                        LIBRARY_OUTPUT_DIRECTORY ${bioquad_cf_py_dir})
  target_link_libraries(bioquad_cffirmware PRIVATE bioquad_cf_firmware_pid_indi Python::Module)
  target_compile_options(bioquad_cffirmware PRIVATE -O2 -w)
  if(Python_SOABI)
    set_target_properties(bioquad_cffirmware PROPERTIES SUFFIX ".${Python_SOABI}${CMAKE_SHARED_MODULE_SUFFIX}")
  endif()

  set(bioquad_cf_tests test_controller_pid.py test_controller_mellinger.py test_controller_brescianini.py
      test_controller_lee.py test_power_distribution.py)
  list(TRANSFORM bioquad_cf_tests PREPEND ${BIOQUAD_CRAZYFLIE_SOURCE_DIR}/test_python/)
  # The firmware's folder is read only: no cache, no bytecode, the build tree as pytest's root.
  add_test(NAME crazyflie_firmware_pytest
           COMMAND ${Python_EXECUTABLE} -B -m pytest -q -p no:cacheprovider --rootdir ${CMAKE_CURRENT_BINARY_DIR}
                   ${bioquad_cf_tests})
  set_tests_properties(crazyflie_firmware_pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${bioquad_cf_py_dir};PYTHONDONTWRITEBYTECODE=1" LABELS "crazyflie")
endif()

# bioquad's driver of the firmware's stabilizer: the structs, signs and units it hands the controllers, its
# thrust map, and every firmware controller flown through it in bioquad's simulator.
bioquad_add_test(test_crazyflie_stabilizer test_crazyflie_stabilizer.cpp)
target_link_libraries(test_crazyflie_stabilizer PRIVATE bioquad_cf_driver bioquad_simcore)

# bioquad's pair in the firmware's controller slot on the Crazyflie's MCU, against the firmware's PID and
# Mellinger (docs/crazyflie.md, "On the Crazyflie's MCU"): a host flight's stabilizer inputs recorded
# (m4f/record.cpp), replayed through the three controllers on the host (m4f/replay.cpp, float) and, built with
# the firmware's flags, under QEMU (m4f/build_m4f.cmake, run_m4f.cmake); m4f_report.py prints flash, RAM and
# instructions per call and fails when the M4F's commands leave the host's beyond its bounds.
add_executable(bioquad_cf_m4f_record m4f/record.cpp)
target_include_directories(bioquad_cf_m4f_record PRIVATE m4f)
target_link_libraries(bioquad_cf_m4f_record PRIVATE bioquad_cf_driver bioquad_simcore bioquad_warnings)
# The host build of the replay: the same source, the firmware's controllers as the driver flies them, and the
# out-of-tree pair in float as on the MCU (not the driver's double one).
add_executable(bioquad_cf_m4f_replay m4f/replay.cpp m4f/host_io.cpp
               ${PROJECT_SOURCE_DIR}/examples/crazyflie/bioquad_oot_controller.cpp)
target_include_directories(bioquad_cf_m4f_replay PRIVATE m4f
                           ${PROJECT_SOURCE_DIR}/examples/crazyflie ${PROJECT_SOURCE_DIR}/examples/firmware)
target_compile_definitions(bioquad_cf_m4f_replay PRIVATE CONFIG_CONTROLLER_OOT=1 BIOQUAD_OOT_SCALAR=float)
target_link_libraries(bioquad_cf_m4f_replay PRIVATE bioquad_cf_firmware_pid_indi bioquad_simcore bioquad_warnings)
find_program(BIOQUAD_ARM_GCC arm-none-eabi-gcc)
find_program(BIOQUAD_ARM_GXX arm-none-eabi-g++)
find_program(BIOQUAD_ARM_SIZE arm-none-eabi-size)
find_program(BIOQUAD_QEMU_ARM qemu-system-arm)
set(bioquad_cf_m4f_missing "")
foreach(tool BIOQUAD_ARM_GCC BIOQUAD_ARM_GXX BIOQUAD_ARM_SIZE BIOQUAD_QEMU_ARM Python3_EXECUTABLE)
  if(NOT ${tool})
    list(APPEND bioquad_cf_m4f_missing ${tool})
  endif()
endforeach()
get_target_property(bioquad_cf_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET bioquad_cf_eigen_dirs 0 bioquad_cf_eigen_dir)
# Bound: every command channel of every controller within 1e-3 of its range over the run, M4F against host
# (measured: 3e-5 for PID and Mellinger, one count of an int16 command; 3e-4 for bb-fbsmc's torques).
add_test(NAME crazyflie_m4f
         COMMAND ${CMAKE_COMMAND} -DRECORD=$<TARGET_FILE:bioquad_cf_m4f_record> -DREPLAY=$<TARGET_FILE:bioquad_cf_m4f_replay>
                 -DTICKS=2000 -DQEMU=${BIOQUAD_QEMU_ARM} -DPYTHON=${Python3_EXECUTABLE} -DSIZE=${BIOQUAD_ARM_SIZE}
                 -DBOUND=1e-3 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/m4f -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DFIRMWARE_DIR=${BIOQUAD_CRAZYFLIE_SOURCE_DIR} -DGCC=${BIOQUAD_ARM_GCC} -DGXX=${BIOQUAD_ARM_GXX}
                 -DEIGEN_DIR=${bioquad_cf_eigen_dir} "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/m4f/run_m4f.cmake)
set_tests_properties(crazyflie_m4f PROPERTIES LABELS "crazyflie" TIMEOUT 300)
if(bioquad_cf_m4f_missing)
  message(STATUS "bioquad: crazyflie_m4f DISABLED, not found: ${bioquad_cf_m4f_missing} (scripts/setup.sh --test installs the ARM toolchain and QEMU)")
  set_tests_properties(crazyflie_m4f PROPERTIES DISABLED TRUE)
endif()
