#pragma once
// Bit sets as text, for logs and reports (the fault, warning and sensor-component names).

#include <cstdint>
#include <string>

namespace wabench::controller {

/// The names of the set bits of `bits`, lowest first, joined by '|'; names[i] names bit i.
inline std::string join_bits(std::uint32_t bits, const char* const* names, int count) {
  std::string s;
  for (int i = 0; i < count; ++i) {
    if (bits & (1u << i)) {
      if (!s.empty()) s += '|';
      s += names[i];
    }
  }
  return s;
}

}  // namespace wabench::controller
