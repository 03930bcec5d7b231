#pragma once
// Recipe fields bound by name and type once, at setup: a BoundField<T> remembers the position of
// its field in a recipe after checking that the recipe holds it with the type T stands for, so
// the control loop reads and writes values without looking names up or guessing positions.
//
// bind() throws BindError naming the field, the recipe direction and both types; get() and set()
// are real-time safe (no allocation) and throw std::bad_variant_access only if the values did
// not come from the bound recipe.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "robot/rtde/error.hpp"
#include "robot/rtde/field_type.hpp"
#include "robot/rtde/recipe.hpp"

namespace wabench::rtde {

/// A field missing from a recipe, or of another type than the caller reads it as.
class BindError : public Error {
 public:
  using Error::Error;
};

/// Position of T among Value's alternatives (kDataTypeCount if it is none of them).
template <typename T, std::size_t I = 0>
constexpr std::size_t value_index() {
  if constexpr (I == kDataTypeCount) {
    return I;
  } else if constexpr (std::is_same_v<std::variant_alternative_t<I, Value>, T>) {
    return I;
  } else {
    return value_index<T, I + 1>();
  }
}

/// FieldType of the Value alternative T (Value's alternatives are in FieldType order).
template <typename T>
constexpr FieldType field_type_of() {
  static_assert(value_index<T>() < kDataTypeCount, "T is not an RTDE value type");
  return static_cast<FieldType>(value_index<T>());
}

template <typename T>
class BoundField {
 public:
  static constexpr FieldType kType = field_type_of<T>();

  BoundField() = default;

  /// The field `name` of `recipe`; throws BindError if it is missing or not of type T.
  static BoundField bind(const Recipe& recipe, std::string_view name, RecipeDirection direction) {
    const char* which = direction == RecipeDirection::kOutputs ? "output" : "input";
    const auto index = recipe.index_of(name);
    if (!index) throw BindError(std::string(which) + " recipe has no field " + std::string(name));
    const FieldType got = recipe.fields()[*index].type;
    if (got != kType)
      throw BindError(std::string(which) + " field " + std::string(name) + " is " +
                      std::string(type_name(got)) + " in the controller's setup reply; expected " +
                      std::string(type_name(kType)));
    BoundField f;
    f.index_ = *index;
    f.bound_ = true;
    return f;
  }

  const T& get(const std::vector<Value>& values) const { return std::get<T>(values.at(index_)); }
  void set(std::vector<Value>& values, const T& v) const { values.at(index_) = v; }
  bool bound() const { return bound_; }
  std::size_t index() const { return index_; }

 private:
  std::size_t index_ = 0;
  bool bound_ = false;
};

}  // namespace wabench::rtde
