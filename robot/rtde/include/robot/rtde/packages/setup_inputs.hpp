#pragma once
// CONTROL_PACKAGE_SETUP_INPUTS 'I': the client names the inputs it will write; the controller
// answers with the recipe id to put in those data packages and one type string per name.

#include <cstdint>
#include <string>
#include <vector>

#include "robot/rtde/field_type.hpp"
#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Client -> controller: comma-separated names.
struct SetupInputsRequest {
  static constexpr PackageType kType = PackageType::kControlPackageSetupInputs;
  std::vector<std::string> names;  ///< input field names, e.g. "input_double_register_24"

  /// Appends the complete package; throws ProtocolError if it would exceed 65535 bytes.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static SetupInputsRequest decode(ByteSpan package);
};

/// Controller -> client: uint8 recipe id, then comma-separated type strings.
struct SetupInputsReply {
  static constexpr PackageType kType = PackageType::kControlPackageSetupInputs;
  std::uint8_t recipe_id = 0;    ///< id to put in input data packages of this recipe
  std::vector<FieldType> types;  ///< one per requested name; may contain kNotFound / kInUse

  /// Appends the complete package; throws ProtocolError if it would exceed 65535 bytes.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed or a type is unknown.
  static SetupInputsReply decode(ByteSpan package);
};

}  // namespace wabench::rtde
