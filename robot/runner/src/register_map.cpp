#include "robot/runner/register_map.hpp"

#include <stdexcept>
#include <string>
#include <type_traits>

namespace wabench::runner {

// Walks trace::RobotStatus's field list: an entry for each field streamed under its own name,
// bound and read as the member's type (int as RTDE's INT32).
struct StatusFields::Lister {
  std::vector<Entry>& entries;
  template <typename T>
  void operator()(const char* name, T trace::RobotStatus::*member, trace::StatusSource source,
                  const char*) {
    if (source != trace::StatusSource::kRtdeOutput) return;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int> ||
                  std::is_same_v<T, std::uint32_t>) {
      using Wire = std::conditional_t<std::is_same_v<T, int>, std::int32_t, T>;
      entries.push_back({name, rtde::BoundField<Wire>(),
                         [member](const Field& field, const std::vector<rtde::Value>& values,
                                  trace::RobotStatus& status) {
                           status.*member = std::get<rtde::BoundField<Wire>>(field).get(values);
                         }});
    } else {
      throw std::logic_error(std::string("trace::RobotStatus::") + name +
                             ": a streamed status field is a double, an int or a std::uint32_t");
    }
  }
};

StatusFields::StatusFields() {
  Lister lister{entries_};
  trace::visit(lister, controller::Fields<trace::RobotStatus>{});
}

namespace {

struct NameCollector {
  std::vector<std::string> names;
  template <typename Field>
  void operator()(const std::string& name, Field&) {
    names.push_back(name);
  }
};

struct Binder {
  const rtde::Recipe& recipe;
  rtde::RecipeDirection direction;
  template <typename T>
  void operator()(const std::string& name, rtde::BoundField<T>& field) {
    field = rtde::BoundField<T>::bind(recipe, name, direction);
  }
};

template <typename Fields>
std::vector<std::string> names_of() {
  Fields fields;
  NameCollector c;
  visit_fields(c, fields);
  return c.names;
}

}  // namespace

std::vector<std::string> input_recipe_names() {
  return names_of<InputFields>();
}

std::vector<std::string> output_recipe_names() {
  return names_of<OutputFields>();
}

OutputFields bind_outputs(const rtde::Recipe& recipe) {
  OutputFields f;
  Binder b{recipe, rtde::RecipeDirection::kOutputs};
  visit_fields(b, f);
  return f;
}

InputFields bind_inputs(const rtde::Recipe& recipe) {
  InputFields f;
  Binder b{recipe, rtde::RecipeDirection::kInputs};
  visit_fields(b, f);
  return f;
}

}  // namespace wabench::runner
