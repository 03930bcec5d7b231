#pragma once
// The 3-byte RTDE package header (uint16 size including the header, uint8 type) and helpers that
// every typed message uses to write and open packages, so size bookkeeping lives in one place.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "robot/rtde/byte_io.hpp"

namespace wabench::rtde {

/// Protocol version this library speaks.
inline constexpr std::uint16_t kProtocolVersion = 2;
/// TCP port of the RTDE interface on a UR controller.
inline constexpr std::uint16_t kDefaultPort = 30004;
/// Bytes of the package header (uint16 size + uint8 type).
inline constexpr std::size_t kHeaderSize = 3;
/// Largest package the uint16 size field can describe.
inline constexpr std::size_t kMaxPackageSize = 65535;

/// Package type byte; the enumerator value is the ASCII code on the wire.
enum class PackageType : std::uint8_t {
  kRequestProtocolVersion = 'V',      ///< 86
  kGetUrcontrolVersion = 'v',         ///< 118
  kTextMessage = 'M',                 ///< 77
  kDataPackage = 'U',                 ///< 85
  kControlPackageSetupOutputs = 'O',  ///< 79
  kControlPackageSetupInputs = 'I',   ///< 73
  kControlPackageStart = 'S',         ///< 83
  kControlPackagePause = 'P',         ///< 80
};

/// Upper-case protocol name of a package type ("CONTROL_PACKAGE_START"), "UNKNOWN" otherwise.
std::string_view package_type_name(PackageType type);

/// True if `code` is one of the eight package types of protocol version 2.
bool is_known_package_type(std::uint8_t code);

/// Decoded header of one package.
struct PackageHeader {
  std::uint16_t size = 0;                        ///< total bytes including the header
  PackageType type = PackageType::kTextMessage;  ///< may hold an unknown code
};

/// Reads the header at the start of `bytes`; throws ProtocolError if fewer than 3 bytes.
PackageHeader read_header(ByteSpan bytes);

/// Type of a complete package (its third byte); throws ProtocolError if shorter than 3 bytes.
PackageType package_type(ByteSpan package);

/// Checks that `package` is exactly one package of type `expected` (size field == span length,
/// type matches) and returns a reader over its payload. Throws ProtocolError otherwise.
ByteReader open_package(ByteSpan package, PackageType expected);

/// Appends a package header with a placeholder size; returns the offset to hand to end_package.
std::size_t begin_package(std::vector<std::uint8_t>& out, PackageType type);

/// Fills in the size of the package begun at `start`; throws ProtocolError if it exceeds 65535.
void end_package(std::vector<std::uint8_t>& out, std::size_t start);

}  // namespace wabench::rtde
