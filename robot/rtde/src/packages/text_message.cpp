#include "robot/rtde/packages/text_message.hpp"

#include <stdexcept>

namespace wabench::rtde {
namespace {

void check_short_string(const std::string& s, const char* what) {
  if (s.size() > 255) {
    throw std::invalid_argument(std::string("TEXT_MESSAGE ") + what + " is " +
                                std::to_string(s.size()) + " bytes; at most 255 fit");
  }
}

void put_short_string(ByteWriter& writer, const std::string& s) {
  writer.put_u8(static_cast<std::uint8_t>(s.size()));
  writer.put_string(s);
}

}  // namespace

std::string level_name(MessageLevel level) {
  switch (level) {
    case MessageLevel::kException:
      return "EXCEPTION";
    case MessageLevel::kError:
      return "ERROR";
    case MessageLevel::kWarning:
      return "WARNING";
    case MessageLevel::kInfo:
      return "INFO";
  }
  return "LEVEL_" + std::to_string(static_cast<unsigned>(level));
}

void TextMessage::encode(std::vector<std::uint8_t>& out) const {
  // Validate both strings before touching `out` so a failure leaves it unchanged.
  check_short_string(message, "message");
  check_short_string(source, "source");
  const std::size_t start = begin_package(out, kType);
  ByteWriter writer(out);
  put_short_string(writer, message);
  put_short_string(writer, source);
  writer.put_u8(static_cast<std::uint8_t>(level));
  end_package(out, start);
}

TextMessage TextMessage::decode(ByteSpan package) {
  ByteReader reader = open_package(package, kType);
  TextMessage msg;
  const std::uint8_t message_len = reader.u8("TEXT_MESSAGE message length");
  msg.message = reader.string(message_len, "TEXT_MESSAGE message");
  const std::uint8_t source_len = reader.u8("TEXT_MESSAGE source length");
  msg.source = reader.string(source_len, "TEXT_MESSAGE source");
  msg.level = static_cast<MessageLevel>(reader.u8("TEXT_MESSAGE level"));
  reader.expect_end("TEXT_MESSAGE");
  return msg;
}

}  // namespace wabench::rtde
