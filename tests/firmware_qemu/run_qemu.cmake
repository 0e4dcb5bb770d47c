# ctest "firmware_qemu_run": runs the firmware under QEMU's Cortex-M4F board with -icount shift=0 (virtual
# time = 1 ns per instruction, so SysTick counts instructions; see examples/firmware/systick.hpp), replays
# the recorded inputs through every pair and writes the float outputs and the measurement log.
#
#   cmake -DQEMU=<qemu-system-arm> -DFIRMWARE=<bioquad_firmware.elf> -DWORK_DIR=<dir> -P run_qemu.cmake
#   (reads WORK_DIR/inputs.bin; writes WORK_DIR/fw_outputs.bin and WORK_DIR/qemu_run.log)
cmake_minimum_required(VERSION 3.21)

foreach(var QEMU FIRMWARE WORK_DIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_qemu: -D${var}=... is required")
  endif()
endforeach()
if(NOT DEFINED TIMEOUT)
  set(TIMEOUT 100)
endif()

file(REMOVE "${WORK_DIR}/fw_outputs.bin" "${WORK_DIR}/qemu_run.log")
set(command "${QEMU}" -M mps2-an386 -nographic -monitor none -serial none -icount shift=0
    -kernel "${FIRMWARE}"
    -semihosting-config "enable=on,target=native,arg=bioquad_firmware,arg=inputs.bin,arg=fw_outputs.bin")
string(REPLACE ";" " " shown "${command}")
message(STATUS "run_qemu: ${shown}")
execute_process(COMMAND ${command} WORKING_DIRECTORY "${WORK_DIR}" TIMEOUT ${TIMEOUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
# Semihosting console output arrives on QEMU's stderr when no chardev is given.
file(WRITE "${WORK_DIR}/qemu_run.log" "${out}${err}")
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_qemu: QEMU exited with '${rc}' (a firmware failure, a fault or the ${TIMEOUT} s timeout)")
endif()
if(NOT "${out}${err}" MATCHES "firmware: done\n")
  message(FATAL_ERROR "run_qemu: the firmware did not finish its replay")
endif()
