# The firmware on a Cortex-M4F under QEMU (issue 5, docs/firmware.md):
#   firmware_record    host, double: record the closed-loop inputs, replay every pair on them
#   firmware_build     configure + build examples/firmware with the arm-none-eabi toolchain file;
#                      the no-heap guard must reject heap_canary.elf
#   firmware_qemu_run  QEMU mps2-an386, -icount shift=0: float replay of every pair, cost per step
#   firmware_compare   float (firmware) against double (host), bounded
#   firmware_cost      prints instructions per step, flash, RAM, stack, against the targets
# scripts/setup.sh installs the toolchain and QEMU. Without them the tests are registered DISABLED
# (firmware_cost also needs python3, standard library only).

# Host tools (double): built with the rest of the suite.
foreach(tool record compare)
  add_executable(bioquad_fw_${tool} ${tool}.cpp)
  target_link_libraries(bioquad_fw_${tool} PRIVATE bioquad::bioquad bioquad_warnings)
  target_include_directories(bioquad_fw_${tool} PRIVATE ${PROJECT_SOURCE_DIR}/examples/firmware)
endforeach()

find_program(BIOQUAD_ARM_GXX arm-none-eabi-g++)
find_program(BIOQUAD_ARM_NM arm-none-eabi-nm)
find_program(BIOQUAD_ARM_SIZE arm-none-eabi-size)
find_program(BIOQUAD_ARM_OBJDUMP arm-none-eabi-objdump)
find_program(BIOQUAD_QEMU_ARM qemu-system-arm)
find_package(Python3 COMPONENTS Interpreter)

set(missing "")
foreach(tool BIOQUAD_ARM_GXX BIOQUAD_ARM_NM BIOQUAD_ARM_SIZE BIOQUAD_ARM_OBJDUMP BIOQUAD_QEMU_ARM)
  if(NOT ${tool})
    list(APPEND missing ${tool})
  endif()
endforeach()
if(missing)
  message(STATUS "bioquad: firmware tests DISABLED, not found: ${missing} "
                 "(scripts/setup.sh installs gcc-arm-none-eabi, libnewlib-arm-none-eabi, "
                 "libstdc++-arm-none-eabi-newlib, qemu-system-arm)")
endif()
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "bioquad: firmware_cost DISABLED, python3 not found")
endif()

set(work ${CMAKE_CURRENT_BINARY_DIR})
set(fw_build ${work}/firmware-build)
set(replay_steps 3000)  # 0.3 s at the paper preset's 10 kHz

add_test(NAME firmware_record
         COMMAND bioquad_fw_record ${replay_steps} inputs.bin host_outputs.bin
         WORKING_DIRECTORY ${work})
set_tests_properties(firmware_record PROPERTIES COST 20)  # started early: tests/sim/CMakeLists.txt, COST

add_test(NAME firmware_build
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${fw_build}
                 -DGENERATOR=${CMAKE_GENERATOR} -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DEIGEN3_DIR=${Eigen3_DIR} -DNM=${BIOQUAD_ARM_NM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_firmware.cmake)

add_test(NAME firmware_qemu_run
         COMMAND ${CMAKE_COMMAND} -DQEMU=${BIOQUAD_QEMU_ARM} -DFIRMWARE=${fw_build}/bioquad_firmware.elf
                 -DWORK_DIR=${work} -DTIMEOUT=100 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.cmake)

# Bounds (docs/firmware.md, "Float against double"): outer-loop channels (thrust, velocity and angle
# commands) within 1e-3 of their range for every pair; rotor speeds and torques of bb-bsmc and bb-sat
# within 1e-2 of full scale. The other pairs' inner-loop differences are reported, not bounded: there
# the float rounding of the angle command, differentiated twice at 10 kHz, is not small (see the doc).
add_test(NAME firmware_compare
         COMMAND bioquad_fw_compare host_outputs.bin fw_outputs.bin --outer 1e-3
                 --inner bb-bsmc=1e-2 --inner bb-sat=1e-2
         WORKING_DIRECTORY ${work})

add_test(NAME firmware_cost
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cost_report.py --build-dir ${fw_build}
                 --log ${work}/qemu_run.log --nm ${BIOQUAD_ARM_NM} --size ${BIOQUAD_ARM_SIZE}
                 --objdump ${BIOQUAD_ARM_OBJDUMP})

set_tests_properties(firmware_record PROPERTIES FIXTURES_SETUP bioquad_fw_inputs TIMEOUT 60)
set_tests_properties(firmware_build PROPERTIES FIXTURES_SETUP bioquad_fw_build TIMEOUT 300 COST 34)
set_tests_properties(firmware_qemu_run PROPERTIES
                     FIXTURES_REQUIRED "bioquad_fw_inputs;bioquad_fw_build" FIXTURES_SETUP bioquad_fw_run TIMEOUT 120)
set_tests_properties(firmware_compare PROPERTIES FIXTURES_REQUIRED "bioquad_fw_inputs;bioquad_fw_run" TIMEOUT 60)
set_tests_properties(firmware_cost PROPERTIES FIXTURES_REQUIRED "bioquad_fw_build;bioquad_fw_run" TIMEOUT 60)
if(missing)
  set_tests_properties(firmware_build firmware_qemu_run firmware_compare firmware_cost PROPERTIES DISABLED TRUE)
elseif(NOT Python3_Interpreter_FOUND)
  set_tests_properties(firmware_cost PROPERTIES DISABLED TRUE)
endif()
