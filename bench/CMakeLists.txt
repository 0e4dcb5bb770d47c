# The benchmark suite of issue 6 (docs/benchmarks.md). Not part of ctest's pass/fail: scripts/bench.sh runs
# it and writes the report. ctest only starts a short smoke run so the suite keeps building and running.

add_executable(bioquad_bench_micro micro.cpp)
target_link_libraries(bioquad_bench_micro PRIVATE bioquad::bioquad bioquad_warnings benchmark::benchmark)

# A fixed amount of work in one function, for callgrind's per-function instruction counts (scripts/bench.sh).
add_executable(bioquad_bench_profile profile.cpp)
target_link_libraries(bioquad_bench_profile PRIVATE bioquad::bioquad bioquad_warnings)

# Runs a command and reports its wall time and peak resident memory (ru_maxrss from wait4).
add_executable(bioquad_bench_rss rss.cpp)
target_link_libraries(bioquad_bench_rss PRIVATE bioquad_warnings)

if(TARGET bioquad_simcore)
  add_executable(bioquad_bench_sim sim.cpp)
  target_link_libraries(bioquad_bench_sim PRIVATE bioquad_simcore bioquad_warnings benchmark::benchmark)
endif()

if(BIOQUAD_BUILD_TESTS)
  add_test(NAME bench_micro_smoke
           COMMAND bioquad_bench_micro --benchmark_filter=shunting|derivative --benchmark_min_time=0.001)
  if(TARGET bioquad_bench_sim)
    add_test(NAME bench_sim_smoke COMMAND bioquad_bench_sim --smoke)
  endif()
endif()
