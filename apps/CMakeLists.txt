find_package(CLI11 2 CONFIG REQUIRED)

add_executable(bioquad_sim bioquad_sim.cpp)
target_link_libraries(bioquad_sim PRIVATE bioquad_simcore bioquad_warnings CLI11::CLI11)

# Randomized flights per controller, sharded, and the merge of shard files (docs/campaign.md).
add_executable(bioquad_campaign bioquad_campaign.cpp)
target_link_libraries(bioquad_campaign PRIVATE bioquad_simcore bioquad_sim_batch bioquad_warnings CLI11::CLI11)

# With the Crazyflie firmware (cmake/crazyflie.cmake): both fly its controllers (cf-*) and are then GPL-3.0
# combined works, which their --help and --version say (docs/crazyflie.md). Without it, they hold no GPL code.
if(bioquad_CRAZYFLIE_ENABLED)
  foreach(app bioquad_sim bioquad_campaign)
    target_link_libraries(${app} PRIVATE bioquad_cf_driver)
    target_compile_definitions(${app} PRIVATE BIOQUAD_WITH_CRAZYFLIE=1)
  endforeach()
endif()

if(BIOQUAD_BUILD_MEASUREMENT_APPS)
  # Measures the integrator choice recorded in docs/simulator.md (not part of the product).
  add_executable(bioquad_cvode_bench bioquad_cvode_bench.cpp)
  target_link_libraries(bioquad_cvode_bench PRIVATE bioquad_simcore bioquad_warnings CLI11::CLI11)

  # Measures the Runge-Kutta integrators against CVODE (docs/simulator.md, "Integrators"; scripts/integrators.sh).
  add_executable(bioquad_integrator_bench bioquad_integrator_bench.cpp)
  target_link_libraries(bioquad_integrator_bench PRIVATE bioquad_simcore bioquad_warnings CLI11::CLI11)
endif()

# Generates the key tables of docs/scenarios.md from the scenario schema; ctest schema_doc_current fails
# when the committed tables are stale.
add_executable(bioquad_schema_doc bioquad_schema_doc.cpp)
target_link_libraries(bioquad_schema_doc PRIVATE bioquad_sim_scenario bioquad_warnings)
