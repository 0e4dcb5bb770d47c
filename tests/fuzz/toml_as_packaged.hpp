// Force-included into the fuzz build (-include): compile toml++'s internal assertions out, as they are
// in the library bioquad links (Debian's libtomlplusplus, built with NDEBUG by GCC, where
// TOML_ASSERT_ASSUME is a no-op). Fuzzing found that toml++ 3.3.0 asserts on `key = [}` (parser.inl,
// parse_value: !is_value_terminator) before it reports the syntax error, which the packaged library
// does; tests/sim/test_scenarios.py keeps that input as a regression case. Everything else is checked
// by AddressSanitizer and UndefinedBehaviorSanitizer as usual.
#pragma once
#define TOML_ASSERT(expr) static_cast<void>(0)
