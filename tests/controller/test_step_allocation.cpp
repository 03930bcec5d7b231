// The control step allocates no heap memory: global operator new is counted around it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "controller/controller.hpp"
#include "harness/rigid_plant.hpp"

namespace {
std::atomic<long> g_allocations{0};
bool g_counting = false;
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace ctl = wabench::controller;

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
    g_allocations = 0;
    g_counting = true;
    status = controller.step(in, 0.002, out);
    g_counting = false;
    allocations += g_allocations.load();
    world.apply(out, 0.002);
    ++steps;
  }
  EXPECT_EQ(status, ctl::StepStatus::kDone);
  EXPECT_GT(steps, 5000);
  EXPECT_EQ(allocations, 0) << "over " << steps << " steps";
  // The counter works: an allocation in the window is seen.
  g_allocations = 0;
  g_counting = true;
  int* volatile probe = new int(3);  // volatile: the pair cannot be elided
  g_counting = false;
  delete probe;
  EXPECT_EQ(g_allocations.load(), 1);
}
