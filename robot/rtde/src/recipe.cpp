#include "robot/rtde/recipe.hpp"

#include <stdexcept>
#include <utility>

#include "robot/rtde/packages/data_package.hpp"
#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {
namespace {

std::string quoted_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i != 0) {
      out += ", ";
    }
    out += "'" + names[i] + "'";
  }
  return out;
}

std::string setup_message(RecipeDirection direction, const std::vector<std::string>& not_found,
                          const std::vector<std::string>& in_use) {
  std::string msg = direction == RecipeDirection::kOutputs ? "output" : "input";
  msg += " recipe setup rejected by the controller:";
  if (!not_found.empty()) {
    msg += " NOT_FOUND " + quoted_list(not_found) +
           " (unknown field: check the spelling and that this controller software version "
           "provides it);";
  }
  if (!in_use.empty()) {
    msg += " IN_USE " + quoted_list(in_use) +
           " (already owned by another RTDE client or a fieldbus adapter such as EtherNet/IP, "
           "which claims input registers 0-23; use registers 24-47 or free the owner);";
  }
  msg.pop_back();  // the trailing ';'
  return msg;
}

const char* direction_name(RecipeDirection direction) {
  return direction == RecipeDirection::kOutputs ? "output" : "input";
}

template <typename Array>
void put_array_f64(ByteWriter& w, const Array& a) {
  for (const double v : a) {
    w.put_f64(v);
  }
}

}  // namespace

SetupError::SetupError(RecipeDirection direction, std::vector<std::string> not_found,
                       std::vector<std::string> in_use)
    : Error("RTDE " + setup_message(direction, not_found, in_use)),
      not_found_(std::move(not_found)),
      in_use_(std::move(in_use)) {}

void check_setup_reply(RecipeDirection direction, const std::vector<std::string>& names,
                       const std::vector<FieldType>& types) {
  if (names.size() != types.size()) {
    throw ProtocolError(std::string(direction_name(direction)) + " setup reply has " +
                        std::to_string(types.size()) + " types for " +
                        std::to_string(names.size()) + " requested names");
  }
  std::vector<std::string> not_found;
  std::vector<std::string> in_use;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (types[i] == FieldType::kNotFound) {
      not_found.push_back(names[i]);
    }
    if (types[i] == FieldType::kInUse) {
      in_use.push_back(names[i]);
    }
  }
  if (!not_found.empty() || !in_use.empty()) {
    throw SetupError(direction, std::move(not_found), std::move(in_use));
  }
}

Recipe::Recipe(std::uint8_t id, std::vector<RecipeField> fields)
    : id_(id), fields_(std::move(fields)) {
  for (const RecipeField& f : fields_) {
    if (!is_data_type(f.type)) {
      throw std::invalid_argument("Recipe field '" + f.name + "' has type " +
                                  std::string(type_name(f.type)) + "; expected a data type");
    }
    fields_size_ += wire_size(f.type);
  }
}

Recipe Recipe::from_setup_reply(RecipeDirection direction, std::uint8_t id,
                                const std::vector<std::string>& names,
                                const std::vector<FieldType>& types) {
  check_setup_reply(direction, names, types);
  std::vector<RecipeField> fields;
  fields.reserve(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    fields.push_back({names[i], types[i]});
  }
  return Recipe(id, std::move(fields));
}

std::size_t Recipe::package_size() const {
  return kHeaderSize + 1 + fields_size_;
}

std::optional<std::size_t> Recipe::index_of(std::string_view name) const {
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (fields_[i].name == name) {
      return i;
    }
  }
  return std::nullopt;
}

std::vector<std::string> Recipe::names() const {
  std::vector<std::string> out;
  out.reserve(fields_.size());
  for (const RecipeField& f : fields_) {
    out.push_back(f.name);
  }
  return out;
}

std::vector<Value> Recipe::default_values() const {
  std::vector<Value> out;
  out.reserve(fields_.size());
  for (const RecipeField& f : fields_) {
    out.push_back(default_value(f.type));
  }
  return out;
}

void Recipe::encode(const std::vector<Value>& values, std::vector<std::uint8_t>& out) const {
  // Check everything first so a mismatch leaves `out` untouched.
  if (values.size() != fields_.size()) {
    throw std::invalid_argument("recipe " + std::to_string(id_) + " has " +
                                std::to_string(fields_.size()) + " fields but " +
                                std::to_string(values.size()) + " values were given");
  }
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    if (value_type(values[i]) != fields_[i].type) {
      throw std::invalid_argument(
          "field '" + fields_[i].name + "' is " + std::string(type_name(fields_[i].type)) +
          " but the value holds " + std::string(type_name(value_type(values[i]))));
    }
  }
  const std::size_t start = begin_package(out, PackageType::kDataPackage);
  ByteWriter w(out);
  w.put_u8(id_);
  for (const Value& value : values) {
    switch (value_type(value)) {
      case FieldType::kBool:
        w.put_bool(std::get<bool>(value));
        break;
      case FieldType::kUint8:
        w.put_u8(std::get<std::uint8_t>(value));
        break;
      case FieldType::kUint32:
        w.put_u32(std::get<std::uint32_t>(value));
        break;
      case FieldType::kUint64:
        w.put_u64(std::get<std::uint64_t>(value));
        break;
      case FieldType::kInt32:
        w.put_i32(std::get<std::int32_t>(value));
        break;
      case FieldType::kDouble:
        w.put_f64(std::get<double>(value));
        break;
      case FieldType::kVector3d:
        put_array_f64(w, std::get<std::array<double, 3>>(value));
        break;
      case FieldType::kVector6d:
        put_array_f64(w, std::get<std::array<double, 6>>(value));
        break;
      case FieldType::kVector6Int32:
        for (const std::int32_t v : std::get<std::array<std::int32_t, 6>>(value)) {
          w.put_i32(v);
        }
        break;
      case FieldType::kVector6Uint32:
        for (const std::uint32_t v : std::get<std::array<std::uint32_t, 6>>(value)) {
          w.put_u32(v);
        }
        break;
      case FieldType::kNotFound:
      case FieldType::kInUse:
        break;  // excluded by the constructor
    }
  }
  end_package(out, start);
}

void Recipe::decode(ByteSpan package, std::vector<Value>& values) const {
  const DataPackageView view = DataPackageView::decode(package);
  if (view.recipe_id != id_) {
    throw ProtocolError("DATA_PACKAGE carries recipe id " + std::to_string(view.recipe_id) +
                        ", expected " + std::to_string(id_));
  }
  decode_fields(view.fields, values);
}

void Recipe::decode_fields(ByteSpan fields, std::vector<Value>& values) const {
  if (fields.size() != fields_size_) {
    throw ProtocolError("DATA_PACKAGE of recipe " + std::to_string(id_) + " has " +
                        std::to_string(fields.size()) + " field bytes, expected " +
                        std::to_string(fields_size_));
  }
  values.resize(fields_.size());
  ByteReader r(fields);
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    // The length check above makes these reads infallible; the names are for safety's sake.
    const char* what = fields_[i].name.c_str();
    switch (fields_[i].type) {
      case FieldType::kBool:
        values[i] = r.boolean(what);
        break;
      case FieldType::kUint8:
        values[i] = r.u8(what);
        break;
      case FieldType::kUint32:
        values[i] = r.u32(what);
        break;
      case FieldType::kUint64:
        values[i] = r.u64(what);
        break;
      case FieldType::kInt32:
        values[i] = r.i32(what);
        break;
      case FieldType::kDouble:
        values[i] = r.f64(what);
        break;
      case FieldType::kVector3d: {
        std::array<double, 3> a{};
        for (double& v : a) {
          v = r.f64(what);
        }
        values[i] = a;
        break;
      }
      case FieldType::kVector6d: {
        std::array<double, 6> a{};
        for (double& v : a) {
          v = r.f64(what);
        }
        values[i] = a;
        break;
      }
      case FieldType::kVector6Int32: {
        std::array<std::int32_t, 6> a{};
        for (std::int32_t& v : a) {
          v = r.i32(what);
        }
        values[i] = a;
        break;
      }
      case FieldType::kVector6Uint32: {
        std::array<std::uint32_t, 6> a{};
        for (std::uint32_t& v : a) {
          v = r.u32(what);
        }
        values[i] = a;
        break;
      }
      case FieldType::kNotFound:
      case FieldType::kInUse:
        break;  // excluded by the constructor
    }
  }
}

}  // namespace wabench::rtde
