#pragma once
// CONTROL_PACKAGE_START 'S' and CONTROL_PACKAGE_PAUSE 'P': header-only requests, answered with a
// uint8 accepted flag.

#include <vector>

#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Client -> controller: start streaming, `00 03 53`.
struct StartRequest {
  static constexpr PackageType kType = PackageType::kControlPackageStart;

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static StartRequest decode(ByteSpan package);
};

/// Controller -> client: `00 04 53 01` accepted, `00 04 53 00` refused.
struct StartReply {
  static constexpr PackageType kType = PackageType::kControlPackageStart;
  bool accepted = false;  ///< false e.g. when no valid output recipe is set up

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static StartReply decode(ByteSpan package);
};

/// Client -> controller: pause streaming, `00 03 50`.
struct PauseRequest {
  static constexpr PackageType kType = PackageType::kControlPackagePause;

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static PauseRequest decode(ByteSpan package);
};

/// Controller -> client: `00 04 50 01` accepted.
struct PauseReply {
  static constexpr PackageType kType = PackageType::kControlPackagePause;
  bool accepted = false;  ///< true once the controller stopped streaming

  /// Appends the complete package to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static PauseReply decode(ByteSpan package);
};

}  // namespace wabench::rtde
