#pragma once
// CONTROL_PACKAGE_SETUP_OUTPUTS 'O': the client names the fields it wants streamed and at which
// rate; the controller answers with a recipe id and one type string per name.

#include <cstdint>
#include <string>
#include <vector>

#include "robot/rtde/field_type.hpp"
#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Client -> controller: double frequency, then comma-separated names.
struct SetupOutputsRequest {
  static constexpr PackageType kType = PackageType::kControlPackageSetupOutputs;
  double frequency_hz = 0.0;       ///< output rate [Hz]; at most 500 (e-Series) or 125 (CB3)
  std::vector<std::string> names;  ///< field names, in the order the data will arrive

  /// Appends the complete package; throws ProtocolError if it would exceed 65535 bytes.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static SetupOutputsRequest decode(ByteSpan package);
};

/// Controller -> client: uint8 recipe id, then comma-separated type strings.
struct SetupOutputsReply {
  static constexpr PackageType kType = PackageType::kControlPackageSetupOutputs;
  std::uint8_t recipe_id = 0;    ///< id the data packages will carry
  std::vector<FieldType> types;  ///< one per requested name; may contain kNotFound

  /// Appends the complete package; throws ProtocolError if it would exceed 65535 bytes.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed or a type is unknown.
  static SetupOutputsReply decode(ByteSpan package);
};

}  // namespace wabench::rtde
