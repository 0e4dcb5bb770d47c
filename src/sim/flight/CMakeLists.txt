# src/sim/flight/serial_ops.cpp re-implements SUNDIALS 6.4.1's serial N_Vector arithmetic (Debian's library is
# built without optimisation; docs/benchmarks.md) and must give the same bits: it is only valid for that
# version. tests/sim/test_serial_ops.cpp checks the equivalence operation by operation.
option(BIOQUAD_SIM_COMPILED_NVECTOR_OPS
       "Use bioquad's compiled copy of SUNDIALS 6.4.1's serial N_Vector arithmetic (src/sim/flight/serial_ops.cpp)" ON)
set(BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION 6.4.1)
if(BIOQUAD_SIM_COMPILED_NVECTOR_OPS AND NOT SUNDIALS_VERSION VERSION_EQUAL BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION)
  if(NOT SUNDIALS_VERSION)
    set(SUNDIALS_VERSION "unknown (no package config and no sundials_config.h found)")
  endif()
  message(FATAL_ERROR
    "bioquad: src/sim/flight/serial_ops.cpp reproduces the serial N_Vector operations of SUNDIALS "
    "${BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION}, but SUNDIALS ${SUNDIALS_VERSION} was found. Configure with "
    "-DBIOQUAD_SIM_COMPILED_NVECTOR_OPS=OFF to use the library's own operations (slower with an unoptimised "
    "SUNDIALS build), or check serial_ops.cpp against nvector_serial.c of this version and update "
    "BIOQUAD_SERIAL_OPS_SUNDIALS_VERSION.")
endif()
message(STATUS "bioquad: SUNDIALS ${SUNDIALS_VERSION}, compiled N_Vector operations ${BIOQUAD_SIM_COMPILED_NVECTOR_OPS}")

# One flight: the simulator loop, CVODE and the fixed-step integrators, the safety limits and the metrics.
bioquad_sim_room(flight
  SOURCES cvode_integrator.cpp cvode_stats.cpp metrics.cpp runge_kutta.cpp safety_limits.cpp simulator.cpp
  PUBLIC bioquad_sim_scenario
  PRIVATE ${bioquad_sundials_libs})
if(BIOQUAD_SIM_COMPILED_NVECTOR_OPS)
  target_sources(bioquad_sim_flight PRIVATE serial_ops.cpp)
  target_compile_definitions(bioquad_sim_flight PRIVATE BIOQUAD_SIM_COMPILED_NVECTOR_OPS=1)
endif()
# serial_ops.cpp reproduces SUNDIALS' vector arithmetic bit for bit: no fused multiply-add contraction.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(serial_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
