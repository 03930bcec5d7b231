#include "robot/runner/register_map.hpp"

namespace wabench::runner {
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
