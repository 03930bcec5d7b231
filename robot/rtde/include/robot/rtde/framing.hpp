#pragma once
// Reassembles RTDE packages from a TCP byte stream: feed whatever recv() returned, pop complete
// packages. Handles packages split over reads and several packages in one read.
//
// A size field below 3 or above the configured maximum means the stream is out of sync (or
// hostile); next() then throws ProtocolError and keeps throwing until reset(): the only sound
// recovery is to drop the connection.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "robot/rtde/byte_io.hpp"
#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Stream reassembler. Not thread-safe. No allocation once its buffer has grown to the largest
/// burst fed between next() calls.
class Framer {
 public:
  /// Framer accepting packages up to `max_package_size` bytes (3..65535, else
  /// std::invalid_argument).
  explicit Framer(std::size_t max_package_size = kMaxPackageSize);

  /// Appends received bytes. Invalidates spans returned by next().
  void feed(ByteSpan chunk);
  /// Pops the next complete package (header included) or nullopt if none is complete yet. The
  /// span stays valid until the next feed() or reset(). Throws ProtocolError on a bad size field.
  std::optional<ByteSpan> next();
  /// Bytes received but not yet returned by next().
  std::size_t buffered() const { return buffer_.size() - read_pos_; }
  /// Largest package size accepted.
  std::size_t max_package_size() const { return max_package_size_; }
  /// Drops all buffered bytes and clears an error state.
  void reset();

 private:
  std::vector<std::uint8_t> buffer_;
  std::size_t read_pos_ = 0;
  std::size_t max_package_size_;
  bool failed_ = false;
};

}  // namespace wabench::rtde
