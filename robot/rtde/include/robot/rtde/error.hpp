#pragma once
// Exception types of the RTDE library. Every failure the library reports derives from rtde::Error,
// so a caller can catch the whole family in one place and still tell the cases apart.

#include <stdexcept>
#include <string>

namespace wabench::rtde {

/// Base of every exception thrown by the RTDE library.
class Error : public std::runtime_error {
 public:
  /// Wraps a human-readable message.
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Bytes on the wire do not form a valid RTDE package (truncated, wrong size, unknown type string).
class ProtocolError : public Error {
 public:
  /// Wraps a message naming what was being read or checked.
  explicit ProtocolError(const std::string& message) : Error("RTDE protocol error: " + message) {}
};

/// A reply did not arrive within the allowed time.
class TimeoutError : public Error {
 public:
  /// Wraps a message naming what was awaited, from whom and for how long.
  explicit TimeoutError(const std::string& message) : Error("RTDE timeout: " + message) {}
};

/// The controller answered a request with "not accepted" (version, START, PAUSE).
class RequestRefused : public Error {
 public:
  /// Wraps a message naming the refused request and its likely causes.
  explicit RequestRefused(const std::string& message) : Error("RTDE request refused: " + message) {}
};

}  // namespace wabench::rtde
