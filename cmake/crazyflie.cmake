# The Crazyflie firmware (Bitcraze, https://github.com/bitcraze/crazyflie-firmware, GPL-3.0) as an optional
# build input of bioquad's Crazyflie targets (docs/crazyflie.md). bioquad's tree holds none of its code: the
# firmware's own C files are compiled in place, from the pinned commit below.
#
#   BIOQUAD_CRAZYFLIE=AUTO (default)  on when FETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE names a local copy
#                                     of the firmware (scripts/test.sh sets it when one is beside the clone)
#   BIOQUAD_CRAZYFLIE=ON              that copy, or else FetchContent clones the pinned commit from GitHub
#   BIOQUAD_CRAZYFLIE=OFF             no Crazyflie targets
#
# Defines, when on: BIOQUAD_CRAZYFLIE_SOURCE_DIR (the firmware's root), the static library
# bioquad_cf_firmware (the firmware's controllers, PID and filters, power distribution: GPL-3.0 code; every
# target linking it is a GPL-3.0 combined work), and bioquad_CRAZYFLIE_ENABLED.

set(BIOQUAD_CRAZYFLIE_COMMIT 2a18fc299d7b48cf094d26c38a79f33dec64b5d7)
set(BIOQUAD_CRAZYFLIE AUTO CACHE STRING
    "Crazyflie targets built against the firmware's own sources (AUTO: when FETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE is set; ON: fetch it if not; OFF)")
set_property(CACHE BIOQUAD_CRAZYFLIE PROPERTY STRINGS AUTO ON OFF)
set(bioquad_CRAZYFLIE_ENABLED OFF)

string(TOUPPER "${BIOQUAD_CRAZYFLIE}" bioquad_cf_mode)
if(NOT bioquad_cf_mode MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "bioquad: BIOQUAD_CRAZYFLIE is '${BIOQUAD_CRAZYFLIE}'; it takes AUTO, ON or OFF")
endif()
if(bioquad_cf_mode STREQUAL "OFF")
  message(STATUS "bioquad: Crazyflie targets and tests off (BIOQUAD_CRAZYFLIE=OFF)")
  return()
endif()
if(bioquad_cf_mode STREQUAL "AUTO" AND NOT FETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE)
  message(STATUS "bioquad: Crazyflie targets and tests skipped: configure with -DFETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE=<crazyflie-firmware at ${BIOQUAD_CRAZYFLIE_COMMIT}>, or -DBIOQUAD_CRAZYFLIE=ON to fetch it from GitHub")
  return()
endif()

include(FetchContent)
# No GIT_SHALLOW: a shallow clone cannot check out a commit by its hash. The firmware's submodules (CMSIS,
# FreeRTOS, ...) are not needed by the sources built here. SOURCE_SUBDIR names a folder the firmware does
# not have, so that FetchContent only makes its sources available.
FetchContent_Declare(crazyflie_firmware
  GIT_REPOSITORY https://github.com/bitcraze/crazyflie-firmware.git
  GIT_TAG ${BIOQUAD_CRAZYFLIE_COMMIT}
  GIT_SUBMODULES ""
  SOURCE_SUBDIR bioquad-no-cmake-project)
FetchContent_MakeAvailable(crazyflie_firmware)
set(BIOQUAD_CRAZYFLIE_SOURCE_DIR ${crazyflie_firmware_SOURCE_DIR})

set(bioquad_cf_src ${BIOQUAD_CRAZYFLIE_SOURCE_DIR}/src)
# The PID's and INDI's files keep their state in file-scope statics (INDI runs the PID's position and
# attitude controllers), some of which their inits do not clear: their own library, below.
set(bioquad_cf_pid_indi_sources
  modules/src/controller/controller_pid.c
  modules/src/controller/position_controller_pid.c
  modules/src/controller/attitude_pid_controller.c
  modules/src/controller/controller_indi.c
  modules/src/controller/position_controller_indi.c)
list(TRANSFORM bioquad_cf_pid_indi_sources PREPEND ${BIOQUAD_CRAZYFLIE_SOURCE_DIR}/src/)
set(bioquad_cf_sources
  modules/src/controller/controller_mellinger.c
  modules/src/controller/controller_brescianini.c
  modules/src/controller/controller_lee.c
  modules/src/power_distribution_quadrotor.c
  utils/src/pid.c
  utils/src/filter.c
  utils/src/num.c)
list(TRANSFORM bioquad_cf_sources PREPEND ${bioquad_cf_src}/)
foreach(f IN LISTS bioquad_cf_sources bioquad_cf_pid_indi_sources)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "bioquad: ${f} not found: ${BIOQUAD_CRAZYFLIE_SOURCE_DIR} is not crazyflie-firmware at ${BIOQUAD_CRAZYFLIE_COMMIT}")
  endif()
endforeach()
message(STATUS "bioquad: Crazyflie targets on, firmware sources in ${BIOQUAD_CRAZYFLIE_SOURCE_DIR} (GPL-3.0)")

enable_language(C)
# The firmware's include folders, after bioquad's shims (examples/crazyflie/shim: the autoconf.h its Kconfig
# would generate for cf2_defconfig, and a config.h without the radio and RTOS headers).
set(BIOQUAD_CRAZYFLIE_INCLUDE_DIRS
  ${PROJECT_SOURCE_DIR}/examples/crazyflie/shim
  ${bioquad_cf_src}/modules/interface
  ${bioquad_cf_src}/modules/interface/controller
  ${bioquad_cf_src}/modules/interface/kalman_core
  ${bioquad_cf_src}/modules/interface/outlierfilter
  ${bioquad_cf_src}/utils/interface
  ${bioquad_cf_src}/utils/interface/lighthouse
  ${bioquad_cf_src}/platform/interface
  ${bioquad_cf_src}/hal/interface
  ${bioquad_cf_src}/drivers/interface)

# GPL-3.0: the firmware's own code, compiled from its files. Anything that links this library is a combined
# work under the GPL-3.0; bioquad's own sources keep bioquad's licence.
add_library(bioquad_cf_firmware STATIC ${bioquad_cf_sources})
target_include_directories(bioquad_cf_firmware SYSTEM PUBLIC ${BIOQUAD_CRAZYFLIE_INCLUDE_DIRS})
# UNIT_TEST_MODE: the firmware's own host-build switch (cffirmware_setup.py): param.h and log.h expand to
# nothing, debug.h prints with printf. -fno-strict-aliasing as the firmware compiles itself. -w: third-party
# code, not held to bioquad's warning flags.
target_compile_definitions(bioquad_cf_firmware PUBLIC UNIT_TEST_MODE)
target_compile_options(bioquad_cf_firmware PRIVATE -O2 -fno-strict-aliasing -w)
set_target_properties(bioquad_cf_firmware PROPERTIES POSITION_INDEPENDENT_CODE ON C_STANDARD 11)
find_library(bioquad_libm m)
if(bioquad_libm)
  target_link_libraries(bioquad_cf_firmware PUBLIC ${bioquad_libm})
endif()
# The PID's and INDI's statics: their objects' .data and .bss renamed to sections of their own, so that the
# driver (crazyflie_controllers.cpp) finds them between the linker's __start_/__stop_ symbols and gives each
# flight the values they had when the program loaded, as a fresh process would.
add_library(bioquad_cf_firmware_pid_indi STATIC ${bioquad_cf_pid_indi_sources})
target_compile_options(bioquad_cf_firmware_pid_indi PRIVATE -O2 -fno-strict-aliasing -w)
set_target_properties(bioquad_cf_firmware_pid_indi PROPERTIES POSITION_INDEPENDENT_CODE ON C_STANDARD 11)
target_link_libraries(bioquad_cf_firmware_pid_indi PUBLIC bioquad_cf_firmware)
add_custom_command(TARGET bioquad_cf_firmware_pid_indi POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} --rename-section .data=bioquad_cf_pid_indi_data
                           --rename-section .bss=bioquad_cf_pid_indi_bss $<TARGET_FILE:bioquad_cf_firmware_pid_indi>
  VERBATIM)
set(bioquad_CRAZYFLIE_ENABLED ON)

# GPL-3.0: bioquad's driver of the firmware's stabilizer tick (src/sim/crazyflie/), which calls the
# firmware's controllers and power distribution; a combined work with them.
# bioquad's pair in the firmware's controller slot (examples/crazyflie/), built for the host in double with any
# pair of the list (BIOQUAD_OOT_ANY_PAIR), as the driver's cf-oot-<pair>. bioquad's source; linked with the
# firmware, a GPL-3.0 combined work.
add_library(bioquad_cf_oot STATIC ${PROJECT_SOURCE_DIR}/examples/crazyflie/bioquad_oot_controller.cpp)
target_include_directories(bioquad_cf_oot PUBLIC ${PROJECT_SOURCE_DIR}/examples/crazyflie)
# CONFIG_CONTROLLER_OOT: the Kconfig option of an out-of-tree controller app (controller.h declares the slot)
target_compile_definitions(bioquad_cf_oot PUBLIC BIOQUAD_OOT_SCALAR=double BIOQUAD_OOT_ANY_PAIR=1 CONFIG_CONTROLLER_OOT=1)
target_link_libraries(bioquad_cf_oot PUBLIC bioquad::bioquad bioquad_cf_firmware PRIVATE bioquad_warnings)
target_compile_features(bioquad_cf_oot PUBLIC cxx_std_17)

# crazyflie_controllers.cpp puts the driver's controllers in the simulator's table of external controllers
# (src/sim/scenario/include/bioquad/sim/external_controller.hpp): bioquad_sim, bioquad_campaign and the Python module
# link this library and register them when the firmware is on, and then say they are GPL-3.0 combined works.
add_library(bioquad_cf_driver STATIC ${PROJECT_SOURCE_DIR}/src/sim/crazyflie/crazyflie_stabilizer.cpp
            ${PROJECT_SOURCE_DIR}/src/sim/crazyflie/crazyflie_controllers.cpp)
target_include_directories(bioquad_cf_driver PUBLIC ${PROJECT_SOURCE_DIR}/src/sim/crazyflie)
target_link_libraries(bioquad_cf_driver PUBLIC bioquad::bioquad bioquad_sim_scenario bioquad_cf_firmware_pid_indi
                      bioquad_cf_firmware bioquad_cf_oot
                      PRIVATE bioquad_warnings)
target_compile_features(bioquad_cf_driver PUBLIC cxx_std_17)
