#pragma once
// DATA_PACKAGE 'U': uint8 recipe id, then the recipe's fields back to back without padding. Same
// layout for outputs (controller -> client) and inputs (client -> controller). This layer handles
// only the envelope; Recipe turns the field bytes into Values and back.

#include <cstdint>
#include <vector>

#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Non-owning view of a data package: recipe id plus the raw field bytes.
struct DataPackageView {
  static constexpr PackageType kType = PackageType::kDataPackage;
  std::uint8_t recipe_id = 0;  ///< recipe the fields follow
  ByteSpan fields;             ///< field bytes; points into the decoded package

  /// Appends the complete package (header, recipe id, field bytes) to `out`.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses the envelope of one complete package without copying; the view borrows `package`.
  static DataPackageView decode(ByteSpan package);
};

}  // namespace wabench::rtde
