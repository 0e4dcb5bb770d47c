#pragma once
/// @file batch.hpp
/// The batched engine (docs/batch.md): many drones per call, in lanes of four (lane.hpp, one AVX2
/// register of doubles) and across threads. Two uses:
///  - run_batch(): closed-loop flights of [P]'s pairs (Backstepping x SlidingMode, e.g. bb-fbsmc), one
///    scenario per drone (its own vehicle, gains, start, helix, constant disturbances, noise seed and
///    safety limits), the plant by classical RK4 (the single-drone simulator's method) or Dormand-Prince 5
///    at the scenario's fixed step (substeps per control period; dopri5 without its error control), rows
///    and metrics as the single-drone simulator's (equal to it to the bounds test_batch states);
///  - BatchEnv: N drones stepped from outside, one call for all (the Gymnasium vector environment).
/// A drone that faults (its state or its controller's values not finite, or a safety limit) is stopped
/// and reported; the other drones of its lane group fly on. Each drone's numbers depend on its own
/// scenario only: not on the drones that share its lanes, nor on the number of threads.

#include <bioquad/sim/campaign.hpp>
#include <bioquad/sim/metrics.hpp>
#include <bioquad/sim/scenario.hpp>
#include <bioquad/sim/simulator.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace bioquad::sim {

/// Why the batched engine cannot fly a scenario (one line), or nothing. It flies [P]'s pairs with every
/// loop at the control rate, on a helix, with the truth or [noise] as measurement, constant disturbances,
/// no motor lag, drag or wind, the rk4 or dopri5 method.
std::optional<std::string> batch_unsupported(const Scenario& s);

/// One drone's flight: as RunResult, with every summary metric (accumulated lane-wise as MetricsAccumulator
/// accumulates them).
struct BatchRun {
  RunResult result;
  Metrics metrics;
};

struct BatchOptions {
  unsigned threads = 1;  ///< worker threads over the lane groups (0: one per hardware thread)
  /// Empty, or one per flight (null: none): observers[i] is given every sample of flight i as the
  /// single-drone simulator gives its observer (a CsvWriter: the trajectory). Returning false stops that
  /// drone (RunStatus::stopped). Called from the worker threads, each observer from one thread only.
  std::vector<SampleObserver*> observers;
};

/// Flies every scenario; result i is flight i's. Throws std::invalid_argument naming the first scenario
/// batch_unsupported() refuses.
std::vector<BatchRun> run_batch(const std::vector<Scenario>& flights, const BatchOptions& options = {});

/// Campaigns on the batched engine (CampaignRun::group, docs/campaign.md "Engines"): the flights that
/// batch_unsupported() accepts fly in lane groups, the others on the single-drone simulator (fly_campaign_flight); the
/// rows say which flew each. Trajectories: every one from the lane groups (Trajectories::all), a failed flight's by
/// flying it again alone on the same engine (failed): the same numbers (a drone's flight does not depend on its lane
/// neighbours).
void fly_campaign_group(const Campaign& c, std::size_t ci, const std::vector<FlightSample>& flights,
                        const CampaignRun& run, std::vector<FlightRow>& rows);

/// Why the batched engine can fly no flight of the campaign (its base scenario with each of its
/// controllers is refused: one line naming the first controller's reason), or nothing.
std::optional<std::string> batch_campaign_unsupported(const Campaign& c);

/// The two action spaces of the environment, each a vector of 4 in [-1, 1] per drone.
enum class BatchAction {
  rotor_speeds,  ///< w_i = w_min + (a_i + 1) / 2 (w_max - w_min), the plant's rotor limits
  thrust_rates,  ///< T = (a_0 + 1) / 2 T_max, w_c_B = a_1..3 max_rate_radps, tracked by the pair's rate law
};

/// N drones of one scenario stepped from outside: reset by mask with a seed per drone, step with an
/// action per drone, the outputs in buffers the caller may view without copying (valid until the next
/// call). One step is one control period of the scenario (its substeps of RK4).
class BatchEnv {
 public:
  static constexpr int observation_size = 12;  ///< p_W - p_d, v_W - v_d, (phi, theta, psi), w_B
  static constexpr int action_size = 4;
  struct Options {
    BatchAction action = BatchAction::rotor_speeds;
    unsigned threads = 1;
    double start_spread_m = 0.5;  ///< a reset puts the drone uniformly within this of the scenario's start [m]
    double max_rate_radps = 10;   ///< thrust_rates: |w_c| per axis at |a| = 1 [rad/s]
    RateLaw rate_law = RateLaw::bio_sliding_mode_firmware;  ///< thrust_rates: the law that tracks the rates
    double duration_s = 0;  ///< an episode's length (truncation) [s]; 0: the scenario's duration
  };
  /// The scenario's plant, start, helix, constant disturbances and safety limits; its rate and substeps
  /// (always RK4: its integrator method is not used), and its controller's model and rate gains for
  /// thrust_rates. Throws std::invalid_argument if its plant cannot be flown (batch_unsupported) or n < 1.
  BatchEnv(const Scenario& s, int n, const Options& options);
  ~BatchEnv();
  BatchEnv(const BatchEnv&) = delete;
  BatchEnv& operator=(const BatchEnv&) = delete;

  int size() const noexcept;
  /// Resets the drones where mask[i] != 0 (every drone if mask is null), drone i from seeds[i] (its own
  /// stream; the previous one's continuation if seeds is null). Writes their observations.
  void reset(const std::uint8_t* mask, const std::uint64_t* seeds);
  /// One control period for every drone: actions is size() x 4, row-major. Gymnasium 1.x's next-step
  /// autoreset: a drone that terminated or was truncated at the previous step is reset instead (its
  /// action ignored, reward 0, both flags false).
  void step(const float* actions);

  const float* observations() const noexcept;       ///< size() x observation_size
  const double* rewards() const noexcept;           ///< -|p_W - p_d| - 0.1 |w_B| per step, per drone
  const std::uint8_t* terminated() const noexcept;  ///< left the scenario's safety limits or not finite
  const std::uint8_t* truncated() const noexcept;   ///< reached the episode's length
  const double* times() const noexcept;             ///< each drone's time in its episode [s]

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bioquad::sim
