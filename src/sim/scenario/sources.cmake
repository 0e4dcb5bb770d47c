# The sources of bioquad_sim_scenario (the scenario model and its TOML loader, no SUNDIALS), relative to
# this folder. Shared with tests/fuzz, which builds them alone with clang and libFuzzer.
set(BIOQUAD_SCENARIO_SOURCES builtin_scenarios.cpp crazyflie_scenario.cpp disturbance.cpp external_controller.cpp input_limits.cpp references.cpp scenario.cpp
    scenario_file.cpp scenario_io.cpp schema.cpp source_errors.cpp text.cpp validate.cpp)
