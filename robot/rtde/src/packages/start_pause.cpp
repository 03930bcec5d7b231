#include "robot/rtde/packages/start_pause.hpp"

namespace wabench::rtde {
namespace {

void encode_flag(std::vector<std::uint8_t>& out, PackageType type, bool accepted) {
  const std::size_t start = begin_package(out, type);
  ByteWriter(out).put_bool(accepted);
  end_package(out, start);
}

bool decode_flag(ByteSpan package, PackageType type) {
  ByteReader reader = open_package(package, type);
  const std::string name(package_type_name(type));
  const bool accepted = reader.boolean((name + " accepted flag").c_str());
  reader.expect_end((name + " reply").c_str());
  return accepted;
}

void decode_empty(ByteSpan package, PackageType type) {
  const std::string what = std::string(package_type_name(type)) + " request";
  open_package(package, type).expect_end(what.c_str());
}

}  // namespace

void StartRequest::encode(std::vector<std::uint8_t>& out) const {
  end_package(out, begin_package(out, kType));
}

StartRequest StartRequest::decode(ByteSpan package) {
  decode_empty(package, kType);
  return {};
}

void StartReply::encode(std::vector<std::uint8_t>& out) const {
  encode_flag(out, kType, accepted);
}

StartReply StartReply::decode(ByteSpan package) {
  StartReply msg;
  msg.accepted = decode_flag(package, kType);
  return msg;
}

void PauseRequest::encode(std::vector<std::uint8_t>& out) const {
  end_package(out, begin_package(out, kType));
}

PauseRequest PauseRequest::decode(ByteSpan package) {
  decode_empty(package, kType);
  return {};
}

void PauseReply::encode(std::vector<std::uint8_t>& out) const {
  encode_flag(out, kType, accepted);
}

PauseReply PauseReply::decode(ByteSpan package) {
  PauseReply msg;
  msg.accepted = decode_flag(package, kType);
  return msg;
}

}  // namespace wabench::rtde
