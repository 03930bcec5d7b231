// libFuzzer entry point over the strict trace reading: any bytes as a trace file, read as
// `wabench metrics`, `replay` and `twin` read one. Bad input may only be refused
// (std::invalid_argument); no crash, no undefined behaviour, no out-of-bounds read.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "robot/trace/csv.hpp"
#include "robot/trace/trace_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace trace = wabench::trace;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const trace::CsvTable table = trace::parse_csv(text, "fuzz");
    const trace::TraceReader reader(table, "fuzz");
    for (std::size_t i = 0; i < reader.rows(); ++i) {
      (void)reader.input(i);
      (void)reader.output(i);
      (void)reader.truth(i);
      (void)reader.robot(i);
    }
  } catch (const std::invalid_argument&) {
    // Refused with a message: what bad input may do.
  }
  return 0;
}
