# Simulator tests: GoogleTest for the core and the executable, Python for the CLI and the plots.
# Whole suite: well under a minute on two cores (runs are shortened with --duration).

bioquad_add_test(test_sim
  test_air.cpp
  test_end_to_end.cpp
  test_held_disturbance.cpp
  test_metrics.cpp
  test_output.cpp
  test_scenario_file.cpp
  test_campaign.cpp
  test_integrators.cpp
  test_schema.cpp
  test_sensors.cpp
  test_simulator.cpp
  test_turbulence.cpp)
target_link_libraries(test_sim PRIVATE bioquad_simcore)
target_compile_definitions(test_sim PRIVATE BIOQUAD_SIM_EXE="$<TARGET_FILE:bioquad_sim>")
add_dependencies(test_sim bioquad_sim bioquad_campaign)
# The batched engine against the single-drone simulator (bioquad/sim/batch.hpp).
bioquad_add_test(test_batch test_batch.cpp)
target_link_libraries(test_batch PRIVATE bioquad_sim_batch)
bioquad_lane_options(test_batch)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The tests of scripts that need matplotlib/numpy run through tests/python/needs.py: with this Python if it
# has them, else with the project's .venv, else they are skipped (exit 77) with the reason.
set(bioquad_needs ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/needs.py)

# The key tables of docs/scenarios.md are generated from the schema: stale tables fail.
add_test(NAME schema_doc_current COMMAND bioquad_schema_doc --check ${PROJECT_SOURCE_DIR}/docs/scenarios.md)

# The campaign command line: bad input, threads/shards byte-identical, merge, resume after SIGKILL, the Slurm
# and GNU parallel recipes, re-running one flight, trajectories (docs/campaign.md).
add_test(NAME sim_campaign_cli
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_cli.py $<TARGET_FILE:bioquad_campaign>
                 $<TARGET_FILE:bioquad_sim> ${PROJECT_SOURCE_DIR})
# Campaigns on the batched engine: the same rows for any threads, shards and --resume, equal to the scalar
# engine's to docs/batch.md's bound, fallback, trajectories, bad input (docs/campaign.md, "Engines").
add_test(NAME sim_campaign_batch_cli
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_batch_cli.py $<TARGET_FILE:bioquad_campaign>)
# A quick slice of the committed robustness campaign (docs/campaign.md): shard 1 of 500 (2 flights with
# every controller), then its report.
set(campaign_dir ${CMAKE_CURRENT_BINARY_DIR}/campaign)
file(MAKE_DIRECTORY ${campaign_dir})
add_test(NAME campaign_slice
         COMMAND ${CMAKE_COMMAND} -E rm -f ${campaign_dir}/slice.csv)
# The sanitizer build (asan preset: 1000) flies one flight of each controller: its programs are ten times slower.
set(BIOQUAD_CAMPAIGN_SLICE_SHARDS 500 CACHE STRING "The campaign slice is shard 1 of this many")
add_test(NAME campaign_slice_run
         COMMAND bioquad_campaign ${PROJECT_SOURCE_DIR}/examples/campaigns/robustness.toml
                 --shard 1/${BIOQUAD_CAMPAIGN_SLICE_SHARDS} --threads 2
                 --out ${campaign_dir}/slice.csv --quiet)
add_test(NAME campaign_slice_report
         COMMAND ${bioquad_needs} matplotlib,numpy ${PROJECT_SOURCE_DIR}/scripts/campaign_report.py ${campaign_dir}/slice.csv
                 --out ${campaign_dir}/figures --param vehicle.mass_kg --markdown -)
set_tests_properties(campaign_slice PROPERTIES FIXTURES_SETUP campaign_clean)
set_tests_properties(campaign_slice_run PROPERTIES FIXTURES_REQUIRED campaign_clean FIXTURES_SETUP campaign_rows)
set_tests_properties(campaign_slice_report PROPERTIES FIXTURES_REQUIRED campaign_rows SKIP_RETURN_CODE 77)

# Bad input, success, standard output, the summary JSON and Ctrl-C, through the executable.
add_test(NAME sim_cli COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:bioquad_sim>)

# time_at_tilt_limit_s against a recount from the logged commands, at each law's own and the common limits.
add_test(NAME sim_limit_metrics
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_limit_metrics.py $<TARGET_FILE:bioquad_sim>)
# The campaign's baselines at both sets of limits fly the campaign's own flights (scripts/campaign_doc.py limits).
add_test(NAME campaign_limits
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_limits.py $<TARGET_FILE:bioquad_campaign>)

# Hostile use: aliases, special files, closed and full descriptors, signals, escaping, input bounds.
add_test(NAME sim_cli_hostile
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_hostile.py $<TARGET_FILE:bioquad_sim>
                 ${PROJECT_SOURCE_DIR}/examples/scenarios)

# The whole-program property test, a quick seeded slice (scripts/hostile.sh runs longer ones): random
# flags, files, outputs, descriptors, signals and full disks; no crash, no temporary left, every output
# its old content or a complete new file.
add_test(NAME sim_hostile_harness
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_harness.py $<TARGET_FILE:bioquad_sim>
                 --seed 1 --runs 150 --seconds 25)
set_tests_properties(sim_hostile_harness PROPERTIES TIMEOUT 240)

# Scenario files: the bad files and flags, a fault of each kind, determinism with noise, the dump.
set(scenario_examples ${PROJECT_SOURCE_DIR}/examples/scenarios)
add_test(NAME sim_scenarios
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_scenarios.py $<TARGET_FILE:bioquad_sim>
                 ${scenario_examples})

# The scenario loader under libFuzzer, ASan and UBSan for 20 s (tests/fuzz), when clang is installed
# (scripts/setup.sh installs clang and libclang-rt-14-dev).
find_program(BIOQUAD_CLANGXX NAMES clang++ clang++-14)
if(BIOQUAD_CLANGXX)
  add_test(NAME fuzz_scenario
           COMMAND ${CMAKE_COMMAND} -DCLANGXX=${BIOQUAD_CLANGXX} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz -DGENERATOR=${CMAKE_GENERATOR}
                   -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM} -DSIM=$<TARGET_FILE:bioquad_sim> -DSECONDS=20
                   -P ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzz.cmake)
  # Already built with ASan and UBSan: the asan preset does not run it again (CMakePresets.json).
  set_tests_properties(fuzz_scenario PROPERTIES TIMEOUT 300 LABELS "fuzz;no_asan")
else()
  message(STATUS "bioquad: fuzz_scenario not built, clang++ not found (scripts/setup.sh installs it)")
endif()

# Every example scenario file runs (1 s of it).
file(GLOB example_files CONFIGURE_DEPENDS ${scenario_examples}/*.toml)
foreach(example ${example_files})
  get_filename_component(name ${example} NAME_WE)
  add_test(NAME sim_example_${name} COMMAND bioquad_sim --scenario ${example} --duration 1 --quiet)
endforeach()

# scripts/plot.py renders simulator output: each scenario, and two controllers overlaid. The CSVs come
# from fixture tests, so the plots run after (and only after) the simulator produced them.
set(sim_csv_dir ${CMAKE_CURRENT_BINARY_DIR}/csv)
file(MAKE_DIRECTORY ${sim_csv_dir})
foreach(run undisturbed:bb-bsmc disturbed:bb-bsmc disturbed:cb-bsmc)
  string(REPLACE ":" ";" parts ${run})
  list(GET parts 0 scenario)
  list(GET parts 1 controller)
  set(name ${scenario}_${controller})
  add_test(NAME sim_csv_${name}
           COMMAND bioquad_sim --scenario ${scenario} --controller ${controller} --duration 2 --quiet
                   --out ${sim_csv_dir}/${name}.csv)
  set_tests_properties(sim_csv_${name} PROPERTIES FIXTURES_SETUP sim_csv_${name})
endforeach()
foreach(plot undisturbed_bb-bsmc disturbed_bb-bsmc)
  add_test(NAME plot_${plot}
           COMMAND ${bioquad_needs} matplotlib,numpy ${PROJECT_SOURCE_DIR}/scripts/plot.py ${sim_csv_dir}/${plot}.csv
                   --out ${CMAKE_CURRENT_BINARY_DIR}/figures/${plot})
  set_tests_properties(plot_${plot} PROPERTIES FIXTURES_REQUIRED sim_csv_${plot} SKIP_RETURN_CODE 77)
endforeach()
add_test(NAME plot_disturbed_overlay
         COMMAND ${bioquad_needs} matplotlib,numpy ${PROJECT_SOURCE_DIR}/scripts/plot.py
                 ${sim_csv_dir}/disturbed_bb-bsmc.csv ${sim_csv_dir}/disturbed_cb-bsmc.csv
                 --out ${CMAKE_CURRENT_BINARY_DIR}/figures/disturbed_overlay)
set_tests_properties(plot_disturbed_overlay PROPERTIES SKIP_RETURN_CODE 77
                     FIXTURES_REQUIRED "sim_csv_disturbed_bb-bsmc;sim_csv_disturbed_cb-bsmc")

# plot.py's own tests on synthetic CSVs.
add_test(NAME plot_script COMMAND ${bioquad_needs} matplotlib,numpy ${PROJECT_SOURCE_DIR}/tests/python/test_plot.py)
set_tests_properties(plot_script PROPERTIES SKIP_RETURN_CODE 77)
# The plots and the campaign report run Python on CSVs only, no code of this build: not run again under asan.
set_tests_properties(plot_undisturbed_bb-bsmc plot_disturbed_bb-bsmc plot_disturbed_overlay plot_script
                     campaign_slice_report PROPERTIES LABELS "no_asan")

# The measurement tool behind docs/simulator.md still runs (a tiny sweep); not in a build without it (asan).
if(TARGET bioquad_cvode_bench)
  add_test(NAME sim_cvode_bench_smoke COMMAND bioquad_cvode_bench --duration 0.01)
endif()

# src/sim/flight/serial_ops.cpp gives the same bits as SUNDIALS' own serial N_Vector operations.
if(BIOQUAD_SIM_COMPILED_NVECTOR_OPS)
  bioquad_add_test(test_serial_ops test_serial_ops.cpp)
  target_include_directories(test_serial_ops PRIVATE ${PROJECT_SOURCE_DIR}/src/sim/flight)
  target_link_libraries(test_serial_ops PRIVATE bioquad_simcore)
endif()

# No exception leaves a campaign's worker thread: its own executable, as it replaces operator new.
bioquad_add_test(test_campaign_threads test_campaign_threads.cpp)
target_link_libraries(test_campaign_threads PRIVATE bioquad_simcore)

# The simulator's rooms (docs/architecture.md): each include in src/sim/ in its room or a room before it.
add_test(NAME sim_rooms COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_rooms.py ${PROJECT_SOURCE_DIR})
set_tests_properties(sim_rooms PROPERTIES LABELS "no_asan")  # reads sources only

# ctest starts the tests of highest COST first (a fresh clone has no timing record of its own): the
# longest, weighted by their seconds on the 2-core machine (under the asan preset where they run there),
# no longer end a run alone.
set_tests_properties(sim_campaign_cli PROPERTIES COST 60)
set_tests_properties(campaign_limits PROPERTIES COST 20)
set_tests_properties(sim_cli_hostile PROPERTIES COST 30)
set_tests_properties(campaign_slice_run PROPERTIES COST 20)
set_tests_properties(sim_hostile_harness PROPERTIES COST 11)
set_tests_properties(sim_scenarios PROPERTIES COST 10)
set_tests_properties(plot_script PROPERTIES COST 30)
if(TEST fuzz_scenario)
  set_tests_properties(fuzz_scenario PROPERTIES COST 74)
endif()
