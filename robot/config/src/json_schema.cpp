// Validation against a JSON Schema by valijson; its errors turned into the project's messages.
#include "robot/config/json_schema.hpp"

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace wabench::config {
namespace {

// valijson's context {"<root>", "[scene]", "[payload]", "[0]"} as the steps scene, payload, 0.
std::vector<std::string> steps_of(const std::vector<std::string>& context) {
  std::vector<std::string> steps;
  for (const auto& part : context)
    if (part.size() >= 2 && part.front() == '[' && part.back() == ']')
      steps.push_back(part.substr(1, part.size() - 2));
  return steps;
}

bool is_index(const std::string& step) {
  return !step.empty() && step.find_first_not_of("0123456789") == std::string::npos;
}

// The steps as the readers name a path: scene.payload[0].
std::string path_of(const std::vector<std::string>& steps) {
  std::string path;
  for (const auto& step : steps)
    path += is_index(step) ? "[" + step + "]" : (path.empty() ? "" : ".") + step;
  return path.empty() ? "the document" : path;
}

// The value at the steps, for the message.
const nlohmann::json* value_at(const nlohmann::json& document,
                               const std::vector<std::string>& steps) {
  const nlohmann::json* node = &document;
  for (const auto& step : steps) {
    if (node->is_array() && is_index(step) && std::stoul(step) < node->size()) {
      node = &(*node)[std::stoul(step)];
    } else if (node->is_object() && node->contains(step)) {
      node = &node->at(step);
    } else {
      return nullptr;
    }
  }
  return node;
}

// The subschema at the steps (through properties, items and an optional's anyOf).
const nlohmann::json* schema_at(const nlohmann::json& schema,
                                const std::vector<std::string>& steps) {
  const nlohmann::json* node = &schema;
  for (const auto& step : steps) {
    if (node->contains("anyOf")) node = &node->at("anyOf").at(0);
    if (node->contains("items")) {
      node = &node->at("items");
    } else if (node->contains("properties") && node->at("properties").contains(step)) {
      node = &node->at("properties").at(step);
    } else {
      return nullptr;
    }
  }
  return node;
}

// What a subschema expects, in the words the field reader uses.
std::string expected_of(const nlohmann::json& s) {
  const nlohmann::json& one = s.contains("anyOf") ? s.at("anyOf").at(0) : s;
  const std::string type = one.value("type", "");
  std::string text;
  if (one.contains("enum")) {
    for (const auto& name : one.at("enum")) text += (text.empty() ? "one of " : ", ") + name.dump();
  } else if (type == "array" && one.contains("minItems")) {
    text = "an array of " + one.at("minItems").dump() + " numbers (each " +
           expected_of(one.at("items")) + ")";
  } else if (one.contains("description")) {
    text = one.at("description").get<std::string>();
    if (type == "integer") text = "an integer, " + text;
  } else if (type == "array") {
    text = "an array";
  } else if (type == "object") {
    text = "an object";
  } else if (type == "integer") {
    text = "an integer";
  } else if (type == "boolean") {
    text = "true or false";
  } else if (type == "string") {
    text = "a string";
  } else {
    text = "a value as the schema says";
  }
  return s.contains("anyOf") ? text + " or null" : text;
}

}  // namespace

void check_against_schema(const nlohmann::json& document, const nlohmann::json& schema,
                          const std::string& where) {
  valijson::Schema parsed;
  valijson::SchemaParser parser;
  valijson::adapters::NlohmannJsonAdapter schema_adapter(schema);
  parser.populateSchema(schema_adapter, parsed);
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter document_adapter(document);
  if (validator.validate(parsed, document_adapter, &results)) return;
  // The deepest error is the one that names the field (its parents only report that a
  // property failed).
  valijson::ValidationResults::Error deepest;
  valijson::ValidationResults::Error error;
  bool first = true;
  while (results.popError(error)) {
    if (first || error.context.size() > deepest.context.size()) deepest = error;
    first = false;
  }
  const std::vector<std::string> steps = steps_of(deepest.context);
  const std::string unknown_mark = "constraints: '";
  const auto mark = deepest.description.find(unknown_mark);
  if (mark != std::string::npos) {
    const std::string key = deepest.description.substr(
        mark + unknown_mark.size(),
        deepest.description.size() - mark - unknown_mark.size() - 2);  // drop "'."
    throw ConfigError(where + ": unknown key " +
                      (steps.empty() ? key : path_of(steps) + "." + key));
  }
  const nlohmann::json* value = value_at(document, steps);
  const nlohmann::json* expected = schema_at(schema, steps);
  throw ConfigError(where + ": invalid value at " + path_of(steps) +
                    (value != nullptr ? ": got " + value->dump() : std::string()) + ", expected " +
                    (expected != nullptr ? expected_of(*expected) : deepest.description));
}

}  // namespace wabench::config
