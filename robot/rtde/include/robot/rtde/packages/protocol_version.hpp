#pragma once
// REQUEST_PROTOCOL_VERSION 'V': client asks for a protocol version, controller accepts or not.

#include <cstdint>
#include <vector>

#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Client -> controller: `00 05 56 00 02` asks for version 2.
struct ProtocolVersionRequest {
  static constexpr PackageType kType = PackageType::kRequestProtocolVersion;
  std::uint16_t version = kProtocolVersion;  ///< requested protocol version

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static ProtocolVersionRequest decode(ByteSpan package);
};

/// Controller -> client: `00 04 56 01` accepts.
struct ProtocolVersionReply {
  static constexpr PackageType kType = PackageType::kRequestProtocolVersion;
  bool accepted = false;  ///< true if the controller speaks the requested version

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static ProtocolVersionReply decode(ByteSpan package);
};

}  // namespace wabench::rtde
