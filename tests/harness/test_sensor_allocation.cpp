// SensorModel::sample() allocates no heap memory: global operator new is counted around it.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "harness/sensor/sensor_model.hpp"

namespace hs = wabench::harness;

TEST(SensorModelSample, AllocatesNothing) {
  for (const auto& name : hs::sensor_preset_names()) {
    hs::SensorParams params = hs::sensor_preset(name);
    params.latency_samples = hs::kMaxLatencySamples;  // the whole ring in use
    hs::SensorModel sensor(params);
    hs::SensorTruth truth;
    wabench::controller::ControllerInput out;
    const wabench::test::CountAllocations counter;
    for (int k = 0; k < 5000; ++k) {
      truth.timestamp_s = 0.002 * k;
      truth.wrench_sensor[2] = -9.81 + 1e-3 * k;
      sensor.sample(truth, out);
    }
    EXPECT_EQ(counter.count(), 0) << name;
  }
}
