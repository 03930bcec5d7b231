// One controller step: mean (BM_ControllerStep), the same with the dt a robot's timestamps give
// (BM_ControllerStepRobotTimestamps: t0 + k x 0.002 for a large t0, as a controller clock computes
// them, so dt jitters in its last bits) and the distribution with its worst case
// (BM_ControllerStepDistribution). Inputs are a recorded whole task (rigid plant, sensor noise),
// replayed in a loop, so every phase of the task is in the measurement.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "controller/controller.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"

namespace ctl = wabench::controller;

namespace {

constexpr double kDt = 0.002;

const std::vector<ctl::ControllerInput>& recorded_task() {
  static const std::vector<ctl::ControllerInput> inputs = [] {
    ctl::ControllerParams params;
    const auto plant = wabench::harness::noisy_plant_for(params);
    ctl::WrenchAwareController controller(params);
    wabench::harness::RigidPlant world(plant);
    ctl::ControllerOutput out;
    std::vector<ctl::ControllerInput> v;
    for (int k = 0; k < 100000; ++k) {
      v.push_back(world.sense());
      if (controller.step(v.back(), kDt, out) != ctl::StepStatus::kOk) break;
      world.apply(out, kDt);
    }
    return v;
  }();
  return inputs;
}

void BM_ControllerStep(benchmark::State& state) {
  const auto& inputs = recorded_task();
  ctl::WrenchAwareController controller{ctl::ControllerParams{}};
  ctl::ControllerOutput out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.step(inputs[i], kDt, out));
    benchmark::ClobberMemory();
    if (++i == inputs.size()) {
      i = 0;
      controller.reset();
    }
  }
  state.counters["task_steps"] = static_cast<double>(inputs.size());
}
BENCHMARK(BM_ControllerStep);

void BM_ControllerStepRobotTimestamps(benchmark::State& state) {
  const auto& inputs = recorded_task();
  constexpr double kT0 = 1234.567;
  std::vector<double> dts(inputs.size());
  long jittered = 0;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const double t = kT0 + static_cast<double>(k) * kDt;
    const double previous = kT0 + (static_cast<double>(k) - 1.0) * kDt;
    dts[k] = t - previous;
    jittered += dts[k] != kDt ? 1 : 0;
  }
  ctl::WrenchAwareController controller{ctl::ControllerParams{}};
  ctl::ControllerOutput out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.step(inputs[i], dts[i], out));
    benchmark::ClobberMemory();
    if (++i == inputs.size()) {
      i = 0;
      controller.reset();
    }
  }
  state.counters["task_steps"] = static_cast<double>(inputs.size());
  state.counters["jittered_share"] =
      static_cast<double>(jittered) / static_cast<double>(dts.size());
}
BENCHMARK(BM_ControllerStepRobotTimestamps);

void BM_ControllerStepDistribution(benchmark::State& state) {
  const auto& inputs = recorded_task();
  ctl::WrenchAwareController controller{ctl::ControllerParams{}};
  ctl::ControllerOutput out;
  std::vector<double> times_ns;
  times_ns.reserve(inputs.size());
  for (auto _ : state) {
    times_ns.clear();
    controller.reset();
    for (const auto& in : inputs) {
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(controller.step(in, kDt, out));
      const auto t1 = std::chrono::steady_clock::now();
      times_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
  }
  std::sort(times_ns.begin(), times_ns.end());
  const auto at = [&](double q) {
    return times_ns[static_cast<std::size_t>(q * static_cast<double>(times_ns.size() - 1))];
  };
  state.counters["median_ns"] = at(0.5);
  state.counters["p99_ns"] = at(0.99);
  state.counters["p999_ns"] = at(0.999);
  state.counters["max_ns"] = times_ns.back();
}
BENCHMARK(BM_ControllerStepDistribution)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
