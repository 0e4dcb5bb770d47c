#pragma once
/// @file flatten.hpp
/// BIOQUAD_SIM_FLATTEN: [[gnu::flatten]] on the simulators' integrator steps, so that the right-hand sides
/// are inlined into them (no call, no register saves per evaluation). A sanitizer build instruments every
/// inlined copy, which took GCC over 15 CPU minutes for
/// runge_kutta.cpp alone and 11 for the batched engine's batch.cpp; there the attribute is dropped (the
/// same arithmetic, only calls remain).

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define BIOQUAD_SIM_FLATTEN
#else
#define BIOQUAD_SIM_FLATTEN [[gnu::flatten]]
#endif
