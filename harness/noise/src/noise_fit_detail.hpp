#pragma once
// Shared by the fit and the estimate of the sensor-noise tool.
#include <cstddef>
#include <vector>

namespace wabench::harness::detail {

/// The median time step of t[begin..end) [s]; 0 with fewer than two samples.
double median_step(const std::vector<double>& t, std::size_t begin, std::size_t end);

}  // namespace wabench::harness::detail
