#include "robot/rtde/packages/setup_inputs.hpp"
#include "robot/rtde/packages/setup_outputs.hpp"
#include "setup_common.hpp"

namespace wabench::rtde {
namespace detail {

void encode_setup_reply(std::vector<std::uint8_t>& out, PackageType type, std::uint8_t recipe_id,
                        const std::vector<FieldType>& types) {
  const std::size_t start = begin_package(out, type);
  ByteWriter writer(out);
  writer.put_u8(recipe_id);
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (i != 0) {
      writer.put_u8(',');
    }
    writer.put_string(type_name(types[i]));
  }
  end_package(out, start);
}

void decode_setup_reply(ByteSpan package, PackageType type, std::uint8_t& recipe_id,
                        std::vector<FieldType>& types) {
  ByteReader reader = open_package(package, type);
  const std::string what = std::string(package_type_name(type)) + " recipe id";
  recipe_id = reader.u8(what.c_str());
  types = parse_type_list(reader.rest_as_string());
}

}  // namespace detail

void SetupOutputsRequest::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter writer(out);
  writer.put_f64(frequency_hz);
  writer.put_string(join_list(names));
  end_package(out, start);
}

SetupOutputsRequest SetupOutputsRequest::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  SetupOutputsRequest msg;
  msg.frequency_hz = reader.f64("CONTROL_PACKAGE_SETUP_OUTPUTS frequency");
  msg.names = split_list(reader.rest_as_string());
  return msg;
}

void SetupOutputsReply::encode(std::vector<std::uint8_t>& out) const {
  detail::encode_setup_reply(out, kType, recipe_id, types);
}

SetupOutputsReply SetupOutputsReply::decode(ByteSpan package) {
  SetupOutputsReply msg;
  detail::decode_setup_reply(package, kType, msg.recipe_id, msg.types);
  return msg;
}

void SetupInputsRequest::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter(out).put_string(join_list(names));
  end_package(out, start);
}

SetupInputsRequest SetupInputsRequest::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  SetupInputsRequest msg;
  msg.names = split_list(reader.rest_as_string());
  return msg;
}

void SetupInputsReply::encode(std::vector<std::uint8_t>& out) const {
  detail::encode_setup_reply(out, kType, recipe_id, types);
}

SetupInputsReply SetupInputsReply::decode(ByteSpan package) {
  SetupInputsReply msg;
  detail::decode_setup_reply(package, kType, msg.recipe_id, msg.types);
  return msg;
}

}  // namespace wabench::rtde
