// libFuzzer entry point over the strict trace reading: any bytes as a trace file, read as
// `wabench metrics`, `replay` and `twin` read one. Bad input may only be refused
// (std::invalid_argument); no crash, no undefined behaviour, no out-of-bounds read.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "robot/trace/trace_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace trace = wabench::trace;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    trace::TraceReader reader(text, "fuzz");
    trace::TraceReader::Position second;
    while (reader.next()) {
      (void)reader.input();
      (void)reader.output();
      (void)reader.truth();
      (void)reader.robot();
      if (reader.row() == 1) second = reader.position();
    }
    // Read again from a row, as the twin does.
    if (reader.rows() > 1) {
      reader.seek(second);
      while (reader.next()) (void)reader.input();
    }
  } catch (const std::invalid_argument&) {
    // Refused with a message: what bad input may do.
  }
  return 0;
}
