// A controller step makes no heap allocation: counted through the global operator new, through
// malloc/calloc/realloc wrapped at link time (-Wl,--wrap), and Eigen's own runtime check.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include "scalars.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include <bioquad/bioquad.hpp>

namespace {
std::atomic<long> allocations{0};
}

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
  ++allocations;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  ++allocations;
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  ++allocations;
  return __real_realloc(p, n);
}
}

void* operator new(std::size_t n) {
  ++allocations;
  if (void* p = __real_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace bioquad;

template <typename Scalar> class NoHeapTest : public ::testing::Test {};
using Scalars = bioquad::test::Scalars;
TYPED_TEST_SUITE(NoHeapTest, Scalars);

TYPED_TEST(NoHeapTest, CascadeStepPlantAndMixerDoNotAllocate) {
  using S = TypeParam;
  const auto preset = paper_preset<S>();
  const Helix<S> helix;
  const RotorAllocation<S> plant_mixer = RotorAllocation<S>::make(preset.vehicle);
  Controller<S> controllers[std::size(controller_kinds)];
  for (std::size_t i = 0; i < std::size(controller_kinds); ++i)
    controllers[i] = Controller<S>(controller_kinds[i].kind, preset.controller);
  PlantState<S> x;
  x.p_W = {S(0), S(0), S(-8)};
  const S dt = S(1) / preset.control_rate_hz;

  const long before = allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int rejected = 0;
  for (int k = 0; k < 2000; ++k) {
    for (auto& c : controllers) rejected += c.update(helix.sample(S(k) * dt), x, dt) != StepResult::ok;
    PlantInput<S> u;
    u.rotor_speed_radps = controllers[5].output().mixer.rotor_speed_radps;
    x = rk4_step(preset.vehicle, plant_mixer, x, u, dt);
    (void)mix(plant_mixer, Wrench<S>{S(2), Vec3<S>::Constant(S(0.01))});
  }
  Eigen::internal::set_is_malloc_allowed(true);
  const long during = allocations.load() - before;

  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(during, 0) << "heap allocations during 2000 steps of six cascades";
}

TYPED_TEST(NoHeapTest, EstimatorAndDragDoNotAllocate) {
  using S = TypeParam;
  const VehicleParams<S> vehicle;
  const RotorAllocation<S> allocation = RotorAllocation<S>::make(vehicle);
  const AeroParams<S> aero{S(0.05), S(0.01), S(0.01)};
  StateEstimator<S> est;
  PlantState<S> x;
  x.v_W = Vec3<S>(S(1), S(0), S(0));
  est.reset(x);
  PlantInput<S> u;
  u.rotor_speed_radps.setConstant(vehicle.hover_rotor_speed());
  const long before = allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int rejected = 0;
  for (int k = 0; k < 1000; ++k) {
    const PlantState<S> dx = derivative_in_air(vehicle, allocation, aero, x, u, Vec3<S>(S(2), S(1), S(0)));
    ImuSample<S> imu{Vec3<S>(S(0.01), S(0), S(0)), dx.v_W + Vec3<S>(S(0), S(0), vehicle.gravity_mps2)};
    rejected += est.predict(imu, S(0.001)) != StepResult::ok;
    if (k % 20 == 0) {
      PositionSample<S> z;
      z.p_W = Vec3<S>::Constant(S(k) * S(1e-3));
      z.age_s = S(0.01);
      z.has_heading = true;
      rejected += est.correct(z) != StepResult::ok;
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(allocations.load() - before, 0) << "heap allocations in the estimator or the drag model";
  EXPECT_TRUE(est.estimate().pack().allFinite());
}

TEST(NoHeapCounter, CountsAnAllocation) {
  // The counter itself works (so the zero above means something).
  static void* volatile sink;  // escapes, so the compiler cannot elide the pairs
  const long before = allocations.load();
  sink = std::malloc(16);
  std::free(sink);
  sink = new int(3);
  delete static_cast<int*>(sink);
  EXPECT_EQ(allocations.load() - before, 2);
}

}  // namespace
