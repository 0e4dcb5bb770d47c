#pragma once
/// @file serial_ops.hpp (private to bioquad_simcore)
/// Compiled replacements for the arithmetic of SUNDIALS' serial N_Vector.
///
/// Why: Debian 12's SUNDIALS 6.4.1 is built without optimisation (its code keeps every loop counter on the
/// stack). On the 12-state plant, 69 % of the simulator's instructions were spent in those N_Vector loops
/// (callgrind, docs/benchmarks.md). The replacements perform the same floating-point operations in the same
/// order, special cases included (e.g. N_VLinearSum's c (x + y) when a == b), so CVODE's results are
/// bit-identical; they are only compiled with the project's flags.

#include <nvector/nvector_serial.h>

namespace bioquad::sim {

/// Points the arithmetic operations of serial vector `v` at the compiled versions. Call it before the
/// vector is cloned (CVodeInit, the nonlinear and linear solvers clone their workspace from it): clones
/// copy the operations table.
void use_compiled_serial_ops(N_Vector v) noexcept;

}  // namespace bioquad::sim
