#pragma once
// GET_URCONTROL_VERSION 'v': the controller software version (e.g. 5.11.4 build 1234).

#include <cstdint>
#include <vector>

#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Client -> controller: header only, `00 03 76`.
struct UrcontrolVersionRequest {
  static constexpr PackageType kType = PackageType::kGetUrcontrolVersion;

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static UrcontrolVersionRequest decode(ByteSpan package);
};

/// Controller -> client: four big-endian uint32.
struct UrcontrolVersionReply {
  static constexpr PackageType kType = PackageType::kGetUrcontrolVersion;
  std::uint32_t major = 0;   ///< e.g. 5 on e-Series
  std::uint32_t minor = 0;   ///< e.g. 11
  std::uint32_t bugfix = 0;  ///< e.g. 4
  std::uint32_t build = 0;   ///< build number

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static UrcontrolVersionReply decode(ByteSpan package);
};

}  // namespace wabench::rtde
