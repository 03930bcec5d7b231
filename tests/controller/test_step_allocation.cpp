// The control step allocates no heap memory: global operator new is counted around it.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "controller/controller.hpp"
#include "harness/rigid_plant.hpp"

namespace ctl = wabench::controller;
using wabench::test::CountAllocations;

TEST(ControllerStep, AllocatesNothingThroughTheWholeTask) {
  ctl::ControllerParams params;
  params.placement.layers = 2;
  wabench::harness::RigidPlantParams plant;
  plant.force_noise_std_N = 0.1;
  plant.torque_noise_std_Nm = 0.005;
  plant.start_tcp_base_m = params.task.waypoints.start_m;
  params.tool.mass_kg = plant.tool_mass_kg;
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

TEST(ControllerStep, TheCounterSeesAnAllocation) {
  const CountAllocations counter;
  int* volatile probe = new int(3);  // volatile: the pair cannot be elided
  delete probe;
  EXPECT_EQ(counter.count(), 1);
}
