# The batched engine (bioquad/sim/batch.hpp, docs/batch.md): lanes of drones, with the lane options
# (bioquad_lane_options: AVX2, no contraction) on its own sources only.
bioquad_sim_room(batch SOURCES batch.cpp batch_campaign.cpp PUBLIC bioquad_simcore PRIVATE Threads::Threads)
bioquad_lane_options(bioquad_sim_batch)
# Its throughput, for scripts/bench_batch.sh (not installed, not in ctest).
add_executable(bioquad_batch_bench batch_bench.cpp)
target_link_libraries(bioquad_batch_bench PRIVATE bioquad_sim_batch bioquad_warnings)
