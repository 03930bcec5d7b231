#include "robot/rtde/packages/protocol_version.hpp"

namespace wabench::rtde {

void ProtocolVersionRequest::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter(out).put_u16(version);
  end_package(out, start);
}

ProtocolVersionRequest ProtocolVersionRequest::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  ProtocolVersionRequest msg;
  msg.version = reader.u16("REQUEST_PROTOCOL_VERSION protocol version");
  reader.expect_end("REQUEST_PROTOCOL_VERSION request");
  return msg;
}

void ProtocolVersionReply::encode(std::vector<std::uint8_t>& out) const {
  const std::size_t start = begin_package(out, kType);
  ByteWriter(out).put_bool(accepted);
  end_package(out, start);
}

ProtocolVersionReply ProtocolVersionReply::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  ProtocolVersionReply msg;
  msg.accepted = reader.boolean("REQUEST_PROTOCOL_VERSION accepted flag");
  reader.expect_end("REQUEST_PROTOCOL_VERSION reply");
  return msg;
}

}  // namespace wabench::rtde
