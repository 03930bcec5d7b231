#include "robot/rtde/packages/urcontrol_version.hpp"

namespace wabench::rtde {

void UrcontrolVersionRequest::encode(std::vector<std::uint8_t>& out) const {
  end_package(out, begin_package(out, kType));
}

UrcontrolVersionRequest UrcontrolVersionRequest::decode(ByteSpan package) {
  open_package(package, kType).expect_end("GET_URCONTROL_VERSION request");
  return {};
}

void UrcontrolVersionReply::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter writer(out);
  writer.put_u32(major);
  writer.put_u32(minor);
  writer.put_u32(bugfix);
  writer.put_u32(build);
  end_package(out, start);
}

UrcontrolVersionReply UrcontrolVersionReply::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  UrcontrolVersionReply msg;
  msg.major = reader.u32("GET_URCONTROL_VERSION major");
  msg.minor = reader.u32("GET_URCONTROL_VERSION minor");
  msg.bugfix = reader.u32("GET_URCONTROL_VERSION bugfix");
  msg.build = reader.u32("GET_URCONTROL_VERSION build");
  reader.expect_end("GET_URCONTROL_VERSION reply");
  return msg;
}

}  // namespace wabench::rtde
