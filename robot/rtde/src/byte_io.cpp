#include "robot/rtde/byte_io.hpp"

#include <cstring>

namespace wabench::rtde {

ByteSpan ByteSpan::subspan(std::size_t offset, std::size_t count) const {
  // Written so that neither comparison can overflow.
  if (offset > size_ || count > size_ - offset) {
    throw ProtocolError("sub-range [" + std::to_string(offset) + ", +" + std::to_string(count) +
                        ") outside a span of " + std::to_string(size_) + " bytes");
  }
  return {data_ + offset, count};
}

void ByteWriter::put_u16(std::uint16_t v) {
  out_->push_back(static_cast<std::uint8_t>(v >> 8U));
  out_->push_back(static_cast<std::uint8_t>(v));
}

void ByteWriter::put_u32(std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) {
    out_->push_back(static_cast<std::uint8_t>(v >> static_cast<unsigned>(shift)));
  }
}

void ByteWriter::put_u64(std::uint64_t v) {
  for (int shift = 56; shift >= 0; shift -= 8) {
    out_->push_back(static_cast<std::uint8_t>(v >> static_cast<unsigned>(shift)));
  }
}

void ByteWriter::put_i32(std::int32_t v) {
  put_u32(static_cast<std::uint32_t>(v));
}

void ByteWriter::put_f64(double v) {
  // memcpy, not a numeric conversion, so every bit (NaN payload, signed zero) is kept.
  std::uint64_t bits = 0;
  static_assert(sizeof bits == sizeof v, "double must be 64-bit IEEE-754");
  std::memcpy(&bits, &v, sizeof bits);
  put_u64(bits);
}

void ByteWriter::put_bytes(ByteSpan bytes) {
  out_->insert(out_->end(), bytes.begin(), bytes.end());
}

void ByteWriter::put_string(std::string_view s) {
  for (const char c : s) {
    out_->push_back(static_cast<std::uint8_t>(c));
  }
}

void ByteWriter::patch_u16(std::size_t offset, std::uint16_t v) {
  if (offset > out_->size() || out_->size() - offset < 2) {
    throw ProtocolError("patch of a uint16 at offset " + std::to_string(offset) +
                        " outside a buffer of " + std::to_string(out_->size()) + " bytes");
  }
  (*out_)[offset] = static_cast<std::uint8_t>(v >> 8U);
  (*out_)[offset + 1] = static_cast<std::uint8_t>(v);
}

void ByteReader::require(std::size_t count, const char* what) const {
  if (count > remaining()) {
    throw ProtocolError("truncated input reading " + std::string(what) + ": need " +
                        std::to_string(count) + " bytes at offset " + std::to_string(pos_) +
                        ", only " + std::to_string(remaining()) + " left");
  }
}

std::uint8_t ByteReader::u8(const char* what) {
  require(1, what);
  return bytes_[pos_++];
}

std::uint16_t ByteReader::u16(const char* what) {
  require(2, what);
  const auto v = static_cast<std::uint16_t>((unsigned{bytes_[pos_]} << 8U) | bytes_[pos_ + 1]);
  pos_ += 2;
  return v;
}

std::uint32_t ByteReader::u32(const char* what) {
  require(4, what);
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    v = (v << 8U) | bytes_[pos_ + i];
  }
  pos_ += 4;
  return v;
}

std::uint64_t ByteReader::u64(const char* what) {
  require(8, what);
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    v = (v << 8U) | bytes_[pos_ + i];
  }
  pos_ += 8;
  return v;
}

std::int32_t ByteReader::i32(const char* what) {
  // Two's-complement reinterpretation; well-defined since C++20 and on every target before.
  return static_cast<std::int32_t>(u32(what));
}

double ByteReader::f64(const char* what) {
  const std::uint64_t bits = u64(what);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

ByteSpan ByteReader::bytes(std::size_t count, const char* what) {
  require(count, what);
  const ByteSpan out{bytes_.data() + pos_, count};
  pos_ += count;
  return out;
}

std::string ByteReader::string(std::size_t count, const char* what) {
  const ByteSpan raw = bytes(count, what);
  return {raw.begin(), raw.end()};
}

std::string ByteReader::rest_as_string() {
  return string(remaining(), "rest of package");
}

void ByteReader::expect_end(const char* what) const {
  if (remaining() != 0) {
    throw ProtocolError(std::to_string(remaining()) + " unexpected trailing bytes after " +
                        std::string(what));
  }
}

}  // namespace wabench::rtde
