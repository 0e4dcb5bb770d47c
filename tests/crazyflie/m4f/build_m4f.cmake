# ctest "crazyflie_m4f" step 3 (run_m4f.cmake): the Crazyflie replay for the Crazyflie's MCU. Every file with
# the firmware's own flags (its Makefile: -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
# -fno-math-errno -Os; bioquad's C++ without exceptions or RTTI), the controllers' objects kept apart so that
# their flash and RAM can be read (m4f_report.py), linked for QEMU's mps2-an386 with examples/firmware's start
# code, semihosting and linker script. Only what the replay needs is compiled. cf_replay.elf links the
# firmware's GPL-3.0 code: a GPL-3.0 combined work, not installed.
#
#   cmake -DSOURCE_DIR=<repo> -DFIRMWARE_DIR=<crazyflie-firmware> -DOUT_DIR=<dir> -DGCC=<arm-none-eabi-gcc>
#         -DGXX=<arm-none-eabi-g++> -DEIGEN_DIR=<dir of Eigen/> [-DLAUNCHER=<ccache>] -P build_m4f.cmake
cmake_minimum_required(VERSION 3.21)
foreach(var SOURCE_DIR FIRMWARE_DIR OUT_DIR GCC GXX EIGEN_DIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "build_m4f: -D${var}=... is required")
  endif()
endforeach()

set(fw ${FIRMWARE_DIR}/src)
set(cpu -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
set(flags ${cpu} -fno-math-errno -Os -DUNIT_TEST_MODE -DCONFIG_CONTROLLER_OOT=1 -DNDEBUG
    -isystem ${SOURCE_DIR}/examples/crazyflie/shim)
foreach(d modules/interface modules/interface/controller modules/interface/kalman_core utils/interface
          utils/interface/lighthouse platform/interface hal/interface drivers/interface)
  list(APPEND flags -isystem ${fw}/${d})
endforeach()
set(cxx_flags ${flags} -std=c++17 -fno-exceptions -fno-rtti -fno-threadsafe-statics -DEIGEN_NO_MALLOC
    -isystem ${EIGEN_DIR} -I${SOURCE_DIR}/include -I${SOURCE_DIR}/src/sim/models/include
    -I${SOURCE_DIR}/src/sim/scenario/include
    -I${SOURCE_DIR}/examples/crazyflie -I${SOURCE_DIR}/examples/firmware -I${SOURCE_DIR}/tests/crazyflie/m4f)

# object name | language | source
set(objects
  "pid_controller_pid|C|${fw}/modules/src/controller/controller_pid.c"
  "pid_position_controller_pid|C|${fw}/modules/src/controller/position_controller_pid.c"
  "pid_attitude_pid_controller|C|${fw}/modules/src/controller/attitude_pid_controller.c"
  "pid_pid|C|${fw}/utils/src/pid.c"
  "pid_filter|C|${fw}/utils/src/filter.c"
  "common_num|C|${fw}/utils/src/num.c"
  "mellinger_controller_mellinger|C|${fw}/modules/src/controller/controller_mellinger.c"
  "oot_bioquad_oot_controller|CXX|${SOURCE_DIR}/examples/crazyflie/bioquad_oot_controller.cpp"
  "harness_replay|CXX|${SOURCE_DIR}/tests/crazyflie/m4f/replay.cpp"
  "harness_startup|CXX|${SOURCE_DIR}/examples/firmware/startup.cpp"
  "harness_semihosting|CXX|${SOURCE_DIR}/examples/firmware/semihosting.cpp"
  "harness_newlib_stubs|CXX|${SOURCE_DIR}/examples/firmware/newlib_stubs.cpp")

file(MAKE_DIRECTORY ${OUT_DIR}/obj)
set(all_objects "")
foreach(entry IN LISTS objects)
  string(REPLACE "|" ";" entry "${entry}")
  list(GET entry 0 name)
  list(GET entry 1 lang)
  list(GET entry 2 source)
  set(object ${OUT_DIR}/obj/${name}.o)
  if(lang STREQUAL "C")
    set(command ${LAUNCHER} ${GCC} ${flags} -std=gnu11 -fno-strict-aliasing -w -c ${source} -o ${object})
  else()
    set(command ${LAUNCHER} ${GXX} ${cxx_flags} -Wall -Wextra -c ${source} -o ${object})
  endif()
  execute_process(COMMAND ${command} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "build_m4f: compiling ${source} failed:\n${err}")
  endif()
  list(APPEND all_objects ${object})
endforeach()

execute_process(COMMAND ${GXX} ${cpu} -nostartfiles -T${SOURCE_DIR}/examples/firmware/mps2_an386.ld -Wl,--gc-sections
                        ${all_objects} -lm -o ${OUT_DIR}/cf_replay.elf
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "build_m4f: linking cf_replay.elf failed:\n${err}")
endif()
message(STATUS "build_m4f: ${OUT_DIR}/cf_replay.elf")
