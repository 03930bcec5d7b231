#pragma once
// Shared wire code of the two setup replies, which differ only in their type byte.

#include <cstdint>
#include <string>
#include <vector>

#include "robot/rtde/field_type.hpp"
#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde::detail {

/// Appends a setup reply (uint8 recipe id + comma-separated type strings) of package `type`.
void encode_setup_reply(std::vector<std::uint8_t>& out, PackageType type, std::uint8_t recipe_id,
                        const std::vector<FieldType>& types);

/// Parses a setup reply of package `type` into id and types; throws ProtocolError if malformed.
void decode_setup_reply(ByteSpan package, PackageType type, std::uint8_t& recipe_id,
                        std::vector<FieldType>& types);

}  // namespace wabench::rtde::detail
