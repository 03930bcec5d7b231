#pragma once
// TEXT_MESSAGE 'M': a log line, sent by the controller (and allowed from the client) with the same
// layout in both directions: uint8 len + message, uint8 len + source, uint8 level.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "robot/rtde/packages/header.hpp"

namespace wabench::rtde {

/// Severity of a text message as sent on the wire.
enum class MessageLevel : std::uint8_t {
  kException = 0,  ///< the controller hit an exception
  kError = 1,      ///< an error
  kWarning = 2,    ///< a warning
  kInfo = 3,       ///< information
};

/// "EXCEPTION", "ERROR", "WARNING", "INFO", or "LEVEL_<n>" for a value outside 0-3.
std::string level_name(MessageLevel level);

/// Text message, both directions. Message and source are each at most 255 bytes.
struct TextMessage {
  static constexpr PackageType kType = PackageType::kTextMessage;
  std::string message;                       ///< the text
  std::string source;                        ///< who sent it, e.g. "RTDE"
  MessageLevel level = MessageLevel::kInfo;  ///< severity (values above 3 are kept as received)

  /// Appends the complete package; throws std::invalid_argument if a string exceeds 255 bytes.
  void encode(std::vector<std::uint8_t>& out) const;
  /// Parses one complete package; throws ProtocolError if malformed.
  static TextMessage decode(ByteSpan package);
};

}  // namespace wabench::rtde
