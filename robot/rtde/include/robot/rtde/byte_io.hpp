#pragma once
// Big-endian (network order) byte writer and bounds-checked reader: the only place where RTDE
// bytes are turned into numbers and back. The reader never touches memory outside its span; every
// shortfall becomes a ProtocolError naming the item being read.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "robot/rtde/error.hpp"

namespace wabench::rtde {

/// Non-owning view of contiguous bytes (C++17 has no std::span).
class ByteSpan {
 public:
  /// Empty view.
  constexpr ByteSpan() = default;
  /// View of `size` bytes starting at `data` (data may be null only when size is 0).
  constexpr ByteSpan(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  /// View of a whole vector; valid while the vector is not resized or destroyed.
  ByteSpan(const std::vector<std::uint8_t>& bytes)  // NOLINT(google-explicit-constructor)
      : data_(bytes.data()), size_(bytes.size()) {}
  /// View of a whole array.
  template <std::size_t N>
  constexpr ByteSpan(
      const std::array<std::uint8_t, N>& bytes)  // NOLINT(google-explicit-constructor)
      : data_(bytes.data()), size_(N) {}

  /// First byte (may be null for an empty view).
  constexpr const std::uint8_t* data() const { return data_; }
  /// Number of bytes.
  constexpr std::size_t size() const { return size_; }
  /// True when the view holds no bytes.
  constexpr bool empty() const { return size_ == 0; }
  /// Iterator to the first byte.
  constexpr const std::uint8_t* begin() const { return data_; }
  /// Iterator past the last byte.
  constexpr const std::uint8_t* end() const { return data_ + size_; }
  /// Byte at `i`; the caller guarantees i < size().
  constexpr std::uint8_t operator[](std::size_t i) const { return data_[i]; }
  /// Sub-view [offset, offset + count); throws ProtocolError if it does not fit.
  ByteSpan subspan(std::size_t offset, std::size_t count) const;
  /// Copy into a new vector.
  std::vector<std::uint8_t> to_vector() const { return {begin(), end()}; }

 private:
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

/// Appends big-endian values to a caller-owned vector (so buffers can be reused across cycles).
class ByteWriter {
 public:
  /// Writes are appended to `out`; existing contents are kept.
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(&out) {}

  /// Appends one byte.
  void put_u8(std::uint8_t v) { out_->push_back(v); }
  /// Appends a bool as one byte, 0 or 1.
  void put_bool(bool v) { out_->push_back(v ? 1 : 0); }
  /// Appends a big-endian uint16.
  void put_u16(std::uint16_t v);
  /// Appends a big-endian uint32.
  void put_u32(std::uint32_t v);
  /// Appends a big-endian uint64.
  void put_u64(std::uint64_t v);
  /// Appends a big-endian two's-complement int32.
  void put_i32(std::int32_t v);
  /// Appends an IEEE-754 double, bit-exact (NaN payloads survive).
  void put_f64(double v);
  /// Appends raw bytes.
  void put_bytes(ByteSpan bytes);
  /// Appends the characters of `s` without length prefix or terminator.
  void put_string(std::string_view s);
  /// Overwrites a big-endian uint16 at `offset` (used to fill in a package size afterwards).
  void patch_u16(std::size_t offset, std::uint16_t v);
  /// Current length of the output vector.
  std::size_t size() const { return out_->size(); }

 private:
  std::vector<std::uint8_t>* out_;
};

/// Reads big-endian values from a span, front to back, checking bounds before every read.
/// Every read takes `what`, a short description used in the ProtocolError on truncation.
class ByteReader {
 public:
  /// Reader over `bytes`, positioned at the first byte.
  explicit ByteReader(ByteSpan bytes) : bytes_(bytes) {}

  /// Reads one byte.
  std::uint8_t u8(const char* what);
  /// Reads one byte as bool (any nonzero value is true).
  bool boolean(const char* what) { return u8(what) != 0; }
  /// Reads a big-endian uint16.
  std::uint16_t u16(const char* what);
  /// Reads a big-endian uint32.
  std::uint32_t u32(const char* what);
  /// Reads a big-endian uint64.
  std::uint64_t u64(const char* what);
  /// Reads a big-endian two's-complement int32.
  std::int32_t i32(const char* what);
  /// Reads an IEEE-754 double, bit-exact.
  double f64(const char* what);
  /// Reads `count` raw bytes as a view into the underlying span.
  ByteSpan bytes(std::size_t count, const char* what);
  /// Reads `count` bytes as a string.
  std::string string(std::size_t count, const char* what);
  /// Reads everything that is left as a string (may be empty).
  std::string rest_as_string();
  /// Throws ProtocolError naming `what` if any bytes are left unread.
  void expect_end(const char* what) const;

  /// Bytes not yet read.
  std::size_t remaining() const { return bytes_.size() - pos_; }
  /// Offset of the next byte to read.
  std::size_t position() const { return pos_; }

 private:
  // Throws unless `count` more bytes are available.
  void require(std::size_t count, const char* what) const;

  ByteSpan bytes_;
  std::size_t pos_ = 0;
};

}  // namespace wabench::rtde
