#pragma once
// A recipe: the ordered (name, type) list a setup reply defines, with its id. Turns Values into a
// DATA_PACKAGE and back, and turns a setup reply with NOT_FOUND / IN_USE into a clear error.
//
// encode() and decode() do not allocate once `out` / `values` have reached their steady size, so
// they may be used every control cycle. Neither is thread-safe on the same output buffer.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/rtde/byte_io.hpp"
#include "robot/rtde/error.hpp"
#include "robot/rtde/field_type.hpp"

namespace wabench::rtde {

/// Which setup a recipe came from; changes only the wording of errors.
enum class RecipeDirection : std::uint8_t {
  kOutputs,  ///< CONTROL_PACKAGE_SETUP_OUTPUTS (controller -> client data)
  kInputs,   ///< CONTROL_PACKAGE_SETUP_INPUTS (client -> controller data)
};

/// One field of a recipe.
struct RecipeField {
  std::string name;                     ///< RTDE field name, e.g. "actual_q"
  FieldType type = FieldType::kDouble;  ///< a data type (never kNotFound / kInUse)
};

/// A setup reply marked fields NOT_FOUND or IN_USE, so the recipe cannot be used.
class SetupError : public Error {
 public:
  /// Builds the message from the offending names.
  SetupError(RecipeDirection direction, std::vector<std::string> not_found,
             std::vector<std::string> in_use);
  /// Names the controller answered NOT_FOUND for (unknown field).
  const std::vector<std::string>& not_found() const { return not_found_; }
  /// Names the controller answered IN_USE for (owned by another client or a fieldbus).
  const std::vector<std::string>& in_use() const { return in_use_; }

 private:
  std::vector<std::string> not_found_;
  std::vector<std::string> in_use_;
};

/// Throws ProtocolError if the counts differ, SetupError if any type is kNotFound or kInUse.
void check_setup_reply(RecipeDirection direction, const std::vector<std::string>& names,
                       const std::vector<FieldType>& types);

/// Ordered field list plus id; immutable after construction.
class Recipe {
 public:
  /// Empty recipe with id 0.
  Recipe() = default;
  /// Recipe from fields; throws std::invalid_argument if a field has a non-data type.
  Recipe(std::uint8_t id, std::vector<RecipeField> fields);
  /// Checks a setup reply with check_setup_reply, then builds the recipe.
  static Recipe from_setup_reply(RecipeDirection direction, std::uint8_t id,
                                 const std::vector<std::string>& names,
                                 const std::vector<FieldType>& types);

  /// Recipe id carried by its data packages.
  std::uint8_t id() const { return id_; }
  /// Fields in wire order.
  const std::vector<RecipeField>& fields() const { return fields_; }
  /// Number of fields.
  std::size_t size() const { return fields_.size(); }
  /// Bytes of field data in one data package (without header and recipe id).
  std::size_t fields_size() const { return fields_size_; }
  /// Bytes of one complete data package (header + recipe id + fields).
  std::size_t package_size() const;
  /// Position of the field called `name`, or nullopt.
  std::optional<std::size_t> index_of(std::string_view name) const;
  /// Field names in order.
  std::vector<std::string> names() const;
  /// One zero value per field, of the right types (a template to fill before encode()).
  std::vector<Value> default_values() const;

  /// Appends a complete DATA_PACKAGE carrying `values` to `out`. Throws std::invalid_argument
  /// naming the field if the count or a value's type does not match; `out` is then unchanged.
  void encode(const std::vector<Value>& values, std::vector<std::uint8_t>& out) const;
  /// Parses a complete DATA_PACKAGE of this recipe into `values` (resized to size()). Throws
  /// ProtocolError on a wrong type, recipe id or length.
  void decode(ByteSpan package, std::vector<Value>& values) const;
  /// Parses just the field bytes (as in DataPackageView::fields) into `values`.
  void decode_fields(ByteSpan fields, std::vector<Value>& values) const;

 private:
  std::uint8_t id_ = 0;
  std::vector<RecipeField> fields_;
  std::size_t fields_size_ = 0;
};

}  // namespace wabench::rtde
