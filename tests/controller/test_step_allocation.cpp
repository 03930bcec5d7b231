// The control step allocates no heap memory: global operator new is counted around it.
#include <gtest/gtest.h>

#include <cstdlib>

#include "allocation_counter.hpp"
#include "controller/controller.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"

namespace ctl = wabench::controller;
using wabench::test::CountAllocations;

TEST(ControllerStep, AllocatesNothingThroughTheWholeTask) {
  ctl::ControllerParams params;
  params.placement.layers = 2;
  const auto plant = wabench::harness::noisy_plant_for(params);
  ctl::WrenchAwareController controller(params);
  wabench::harness::RigidPlant world(plant);
  ctl::ControllerOutput out;
  long steps = 0;
  long allocations = 0;
  ctl::StepStatus status = ctl::StepStatus::kOk;
  while (status == ctl::StepStatus::kOk && steps < 100000) {
    const ctl::ControllerInput& in = world.sense();
    {
      const CountAllocations counter;
      status = controller.step(in, 0.002, out);
      allocations += counter.count();
    }
    world.apply(out, 0.002);
    ++steps;
  }
  EXPECT_EQ(status, ctl::StepStatus::kDone);
  EXPECT_GT(steps, 5000);
  EXPECT_EQ(allocations, 0) << "over " << steps << " steps";
}

TEST(ControllerStep, TheCounterSeesEveryKindOfAllocation) {
  {
    const CountAllocations counter;
    int* volatile probe = new int(3);  // volatile: the pair cannot be elided
    delete probe;
    EXPECT_EQ(counter.count(), 1);
  }
  {
    // Over-aligned new (Eigen's aligned types, alignas) goes through its own operator.
    struct alignas(64) Wide {
      double v[8];
    };
    const CountAllocations counter;
    Wide* volatile probe = new Wide();
    delete probe;
    EXPECT_EQ(counter.count(), 1);
  }
  if (!CountAllocations::counts_c_allocator()) GTEST_SKIP() << "C allocator not interposed here";
  const CountAllocations counter;
  void* volatile a = std::malloc(16);
  void* volatile b = std::calloc(4, 8);
  void* volatile c = std::realloc(a, 64);
  void* d = nullptr;
  EXPECT_EQ(posix_memalign(&d, 64, 128), 0);
  void* volatile e = std::aligned_alloc(64, 128);
  std::free(c);
  std::free(b);
  std::free(d);
  std::free(e);
  EXPECT_EQ(counter.count(), 5);
}
