#include "robot/rtde/framing.hpp"

#include <stdexcept>
#include <string>

namespace wabench::rtde {

Framer::Framer(std::size_t max_package_size) : max_package_size_(max_package_size) {
  if (max_package_size < kHeaderSize || max_package_size > kMaxPackageSize) {
    throw std::invalid_argument("Framer max_package_size is " + std::to_string(max_package_size) +
                                "; expected 3..65535");
  }
}

void Framer::feed(ByteSpan chunk) {
  if (chunk.empty()) {
    return;
  }
  // Drop consumed bytes before appending, so the buffer does not grow with the stream.
  if (read_pos_ != 0) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_pos_));
    read_pos_ = 0;
  }
  buffer_.insert(buffer_.end(), chunk.begin(), chunk.end());
}

std::optional<ByteSpan> Framer::next() {
  const std::size_t available = buffered();
  if (failed_) {
    throw ProtocolError("stream is out of sync after an invalid package size; reconnect");
  }
  if (available < 2) {
    return std::nullopt;
  }
  const std::uint8_t* p = buffer_.data() + read_pos_;
  const std::size_t size = (std::size_t{p[0]} << 8U) | p[1];
  if (size < kHeaderSize || size > max_package_size_) {
    failed_ = true;
    throw ProtocolError("package size field " + std::to_string(size) + " outside 3.." +
                        std::to_string(max_package_size_) + " (" + std::to_string(available) +
                        " bytes buffered)");
  }
  if (available < size) {
    return std::nullopt;
  }
  read_pos_ += size;
  return ByteSpan{p, size};
}

void Framer::reset() {
  buffer_.clear();
  read_pos_ = 0;
  failed_ = false;
}

}  // namespace wabench::rtde
