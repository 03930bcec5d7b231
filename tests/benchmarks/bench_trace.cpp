// Writing a trace: one row of a recorded whole task (rigid plant, sensor noise) with the writer
// that skips repeated fields (BM_TraceRow) and without (BM_TraceRowUncached), and one number of
// those rows written by format_double (BM_Number/FormatDouble) against std::to_chars
// (BM_Number/StdToChars), which it matches byte for byte.
#include <benchmark/benchmark.h>

#include <charconv>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "harness/rigid_plant/rigid_plant.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/trace_schema.hpp"

namespace ctl = wabench::controller;
namespace tr = wabench::trace;

namespace {

constexpr double kDt = 0.002;

struct Step {
  ctl::ControllerInput input;
  ctl::ControllerOutput output;
};

const std::vector<Step>& recorded_task() {
  static const std::vector<Step> steps = [] {
    ctl::ControllerParams params;
    const auto plant = wabench::harness::noisy_plant_for(params);
    ctl::WrenchAwareController controller(params);
    wabench::harness::RigidPlant world(plant);
    std::vector<Step> v;
    for (int k = 0; k < 100000; ++k) {
      Step s;
      s.input = world.sense();
      const auto status = controller.step(s.input, kDt, s.output);
      v.push_back(s);
      if (status != ctl::StepStatus::kOk) break;
      world.apply(s.output, kDt);
    }
    return v;
  }();
  return steps;
}

// Every number of every row, in file order.
const std::vector<double>& recorded_numbers() {
  static const std::vector<double> numbers = [] {
    std::vector<double> v;
    for (const Step& s : recorded_task()) {
      const tr::TraceSample sample{&s.input, &s.output, nullptr, nullptr};
      for (const auto& column : tr::trace_columns()) {
        double x = 0.0;
        if (column.number && column.number(sample, x)) v.push_back(x);
      }
    }
    return v;
  }();
  return numbers;
}

void BM_TraceRow(benchmark::State& state) {
  const auto& steps = recorded_task();
  tr::TraceRowWriter writer;
  std::size_t i = 0;
  for (auto _ : state) {
    writer.append_row({&steps[i].input, &steps[i].output, nullptr, nullptr});
    if (writer.block().size() > (1u << 16)) writer.clear_block();
    if (++i == steps.size()) i = 0;
  }
  state.counters["columns"] = static_cast<double>(tr::trace_columns().size());
}
BENCHMARK(BM_TraceRow);

void BM_TraceRowUncached(benchmark::State& state) {
  const auto& steps = recorded_task();
  std::string row;
  std::size_t i = 0;
  for (auto _ : state) {
    row.clear();
    tr::append_trace_row(row, {&steps[i].input, &steps[i].output, nullptr, nullptr});
    benchmark::DoNotOptimize(row.data());
    if (++i == steps.size()) i = 0;
  }
}
BENCHMARK(BM_TraceRowUncached);

char* through_format_double(char* first, char* last, double v) {
  return tr::format_double(first, last, v);
}

char* through_std_to_chars(char* first, char* last, double v) {
  return std::to_chars(first, last, v).ptr;
}

void BM_Number(benchmark::State& state, char* (*format)(char*, char*, double)) {
  const auto& numbers = recorded_numbers();
  char text[tr::kDoubleScratchChars];
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(format(text, text + sizeof text, numbers[i]));
    benchmark::ClobberMemory();
    if (++i == numbers.size()) i = 0;
  }
}
BENCHMARK_CAPTURE(BM_Number, FormatDouble, through_format_double);
BENCHMARK_CAPTURE(BM_Number, StdToChars, through_std_to_chars);

}  // namespace

BENCHMARK_MAIN();
