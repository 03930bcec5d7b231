#pragma once
/// One field list per parameter struct, for reading, writing and validating it.
///
/// A struct lists its fields once, in a visit(visitor, struct) function found by ADL:
///   v("mass_kg", p.mass_kg, fields::kPositive);
/// Each entry names the field and, for numbers, the rule its value must meet (element-wise for
/// vectors, for a present optional and for each item of a list). The JSON reader and writer
/// (robot/config) and validate_fields() below walk the same list, so a field cannot be read
/// without being checked. Checks that relate two fields stay in the struct's validate().

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "controller/number_text.hpp"

namespace wabench::fields {

/// What a number must be: finite and within [lo, hi] (an open end excludes its bound).
struct Rule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  const char* expected = "a finite number";

  constexpr bool accepts(double v) const {
    return v == v && v != std::numeric_limits<double>::infinity() &&
           v != -std::numeric_limits<double>::infinity() && (lo_open ? v > lo : v >= lo) &&
           (hi_open ? v < hi : v <= hi);
  }
};

inline constexpr Rule kFinite{};
inline constexpr Rule kPositive{0.0, std::numeric_limits<double>::infinity(), true, false,
                                "a finite number > 0"};
inline constexpr Rule kNonNegative{0.0, std::numeric_limits<double>::infinity(), false, false,
                                   "a finite number >= 0"};
/// Closed interval [lo, hi]; `expected` says it in words for the error message.
constexpr Rule range(double lo, double hi, const char* expected) {
  return Rule{lo, hi, false, false, expected};
}
/// [lo, infinity).
constexpr Rule at_least(double lo, const char* expected) {
  return Rule{lo, std::numeric_limits<double>::infinity(), false, false, expected};
}
/// Half-open interval (lo, hi].
constexpr Rule above_up_to(double lo, double hi, const char* expected) {
  return Rule{lo, hi, true, false, expected};
}
/// Half-open interval [lo, hi).
constexpr Rule from_below(double lo, double hi, const char* expected) {
  return Rule{lo, hi, false, true, expected};
}

/// Names of an enum's values in configs and messages; a struct's header specialises
/// enum_table(E{}) for each enum it lists.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// The error of a rule or cross-field check: "invalid value at <path>: got <v>, expected <...>".
[[noreturn]] inline void reject(const std::string& path, const std::string& value,
                                const std::string& expected) {
  throw std::invalid_argument("invalid value at " + path + ": got " + value + ", expected " +
                              expected);
}
[[noreturn]] inline void reject(const std::string& path, double value,
                                const std::string& expected) {
  reject(path, controller::number_text(value), expected);
}

/// Checks every listed field against its rule; throws std::invalid_argument (reject()) naming
/// the full path, e.g. "controller.admittance.mass_kg[1]".
class Validator {
 public:
  explicit Validator(std::string path) : path_(std::move(path)) {}

  template <typename T>
  void operator()(const char* key, const T& field, const Rule& rule = kFinite) {
    check(field, path_.empty() ? std::string(key) : path_ + "." + key, rule);
  }

 private:
  static void check(double v, const std::string& path, const Rule& rule) {
    if (!rule.accepts(v)) reject(path, v, rule.expected);
  }
  static void check(int v, const std::string& path, const Rule& rule) {
    if (!rule.accepts(static_cast<double>(v))) reject(path, std::to_string(v), rule.expected);
  }
  static void check(std::uint64_t, const std::string&, const Rule&) {}
  static void check(bool, const std::string&, const Rule&) {}
  static void check(const std::string&, const std::string&, const Rule&) {}
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static void check(E, const std::string&, const Rule&) {}
  template <int N>
  static void check(const Eigen::Matrix<double, N, 1>& v, const std::string& path,
                    const Rule& rule) {
    for (int i = 0; i < N; ++i) check(v[i], path + "[" + std::to_string(i) + "]", rule);
  }
  template <typename T>
  static void check(const std::optional<T>& v, const std::string& path, const Rule& rule) {
    if (v) check(*v, path, rule);
  }
  template <typename T>
  static void check(const std::vector<T>& v, const std::string& path, const Rule& rule) {
    for (std::size_t i = 0; i < v.size(); ++i)
      check(v[i], path + "[" + std::to_string(i) + "]", rule);
  }
  // A nested struct: anything with a visit() overload.
  template <typename T, std::enable_if_t<std::is_class_v<T>, int> = 0>
  static auto check(const T& v, const std::string& path, const Rule&)
      -> decltype(visit(std::declval<Validator&>(), const_cast<T&>(v)), void()) {
    Validator sub(path);
    visit(sub, const_cast<T&>(v));  // the validator only reads
  }

  std::string path_;
};

/// Every field of `value` against its rule, paths starting at `root` (e.g. "controller").
template <typename T>
void validate_fields(const T& value, const std::string& root) {
  Validator v(root);
  visit(v, const_cast<T&>(value));  // the validator only reads
}

}  // namespace wabench::fields
