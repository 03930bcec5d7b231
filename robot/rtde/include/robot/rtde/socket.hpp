#pragma once
// RAII POSIX TCP sockets with timeouts: a connected stream socket for clients and servers, and a
// loopback listener on an ephemeral port for servers and tests. Sockets are non-blocking inside;
// every wait goes through ppoll() so no call blocks longer than its timeout.
//
// Errors are SocketError naming the peer (host:port) and the errno text. Not thread-safe, except
// that one thread may send while another receives on the same socket.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "robot/rtde/byte_io.hpp"
#include "robot/rtde/error.hpp"

namespace wabench::rtde {

/// A socket call failed, or the peer closed the connection.
class SocketError : public Error {
 public:
  /// Wraps a message naming the operation, the peer and the errno text; `error_number` is that
  /// errno (0 for failures without one: timeout, closed by the peer).
  explicit SocketError(const std::string& message, int error_number = 0)
      : Error("RTDE socket: " + message), error_number_(error_number) {}
  /// The errno of the failed call, or 0 (lets a caller report it under its own name).
  int error_number() const { return error_number_; }

 private:
  int error_number_ = 0;
};

/// Connected TCP stream socket (TCP_NODELAY set). Move-only; closes on destruction.
class TcpSocket {
 public:
  /// Not connected.
  TcpSocket() = default;
  /// Takes ownership of connected descriptor `fd`; `peer` is used in error messages.
  TcpSocket(int fd, std::string peer);
  TcpSocket(const TcpSocket&) = delete;
  TcpSocket& operator=(const TcpSocket&) = delete;
  /// Moves the descriptor; `other` becomes not connected.
  TcpSocket(TcpSocket&& other) noexcept;
  /// Closes the own descriptor, then takes `other`'s.
  TcpSocket& operator=(TcpSocket&& other) noexcept;
  /// Closes the descriptor.
  ~TcpSocket();

  /// Resolves `host` and connects to `port` within `timeout`; throws SocketError naming both.
  static TcpSocket connect(const std::string& host, std::uint16_t port,
                           std::chrono::milliseconds timeout);

  /// Sends every byte within `timeout` (total); throws SocketError on error, close or timeout.
  void send_all(ByteSpan data, std::chrono::milliseconds timeout);
  /// Receives up to `capacity` bytes, waiting at most `timeout`; returns 0 on timeout. Throws
  /// SocketError when the peer has closed the connection or on error.
  std::size_t receive(std::uint8_t* buffer, std::size_t capacity,
                      std::chrono::milliseconds timeout);
  /// The same, waiting until `deadline` (to the microsecond: the 2 ms RTDE cycle needs better
  /// than millisecond deadlines).
  std::size_t receive_until(std::uint8_t* buffer, std::size_t capacity,
                            std::chrono::steady_clock::time_point deadline);
  /// Shuts down both directions (the peer sees end of stream) without closing the descriptor.
  void shutdown();
  /// Closes the descriptor now.
  void close();
  /// True while a descriptor is held.
  bool is_open() const { return fd_ >= 0; }
  /// The descriptor, or -1.
  int fd() const { return fd_; }
  /// "host:port" of the other end, for messages.
  const std::string& peer() const { return peer_; }

 private:
  int fd_ = -1;
  std::string peer_;
};

/// Listening TCP socket bound to 127.0.0.1. Move-only; closes on destruction.
class TcpListener {
 public:
  /// Not listening.
  TcpListener() = default;
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  /// Moves the descriptor.
  TcpListener(TcpListener&& other) noexcept;
  /// Closes the own descriptor, then takes `other`'s.
  TcpListener& operator=(TcpListener&& other) noexcept;
  /// Closes the descriptor.
  ~TcpListener();

  /// Binds 127.0.0.1:`port` (0 = let the kernel choose) and listens; throws SocketError.
  static TcpListener bind_loopback(std::uint16_t port = 0);
  /// Port actually bound (the chosen one when 0 was requested).
  std::uint16_t port() const { return port_; }
  /// Waits up to `timeout` for a connection; nullopt on timeout, SocketError on error.
  std::optional<TcpSocket> accept(std::chrono::milliseconds timeout);
  /// Closes the descriptor now.
  void close();
  /// True while listening.
  bool is_open() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace wabench::rtde
