#include "robot/rtde/socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <utility>

namespace wabench::rtde {
namespace {

using Clock = std::chrono::steady_clock;

std::string errno_text(int err) {
  return std::string(std::strerror(err));
}

[[noreturn]] void fail(const std::string& what, const std::string& peer, int err) {
  throw SocketError(what + " " + peer + ": " + errno_text(err), err);
}

void set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    throw SocketError("fcntl(O_NONBLOCK): " + errno_text(errno));
  }
}

void set_nodelay(int fd) {
  // Packages are small and latency matters more than throughput: no Nagle coalescing.
  const int one = 1;
  if (::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) < 0) {
    throw SocketError("setsockopt(TCP_NODELAY): " + errno_text(errno));
  }
}

// Time left until `deadline`, for ppoll(); zero once it has passed.
timespec remaining(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
  timespec ts{};
  if (left.count() > 0) {
    ts.tv_sec = static_cast<time_t>(left.count() / 1000000000);
    ts.tv_nsec = static_cast<long>(left.count() % 1000000000);
  }
  return ts;
}

// ppoll() one descriptor until `events` or the deadline, retrying on EINTR. Returns revents, or
// 0 on timeout. ppoll, unlike poll, takes the deadline to the nanosecond.
short wait_for(int fd, short events, Clock::time_point deadline, const std::string& what,
               const std::string& peer) {
  while (true) {
    pollfd pfd{fd, events, 0};
    const timespec ts = remaining(deadline);
    const int rc = ::ppoll(&pfd, 1, &ts, nullptr);
    if (rc > 0) {
      return pfd.revents;
    }
    if (rc == 0) {
      if (Clock::now() >= deadline) {
        return 0;
      }
      continue;
    }
    if (errno != EINTR) {
      fail(what, peer, errno);
    }
  }
}

void close_fd(int& fd) {
  if (fd >= 0) {
    ::close(fd);
    fd = -1;
  }
}

// Non-blocking connect to one resolved address, bounded by `deadline`.
TcpSocket connect_one(const addrinfo& ai, const std::string& peer, Clock::time_point deadline,
                      std::chrono::milliseconds timeout) {
  const int fd = ::socket(ai.ai_family, ai.ai_socktype | SOCK_CLOEXEC, ai.ai_protocol);
  if (fd < 0) {
    fail("socket for", peer, errno);
  }
  TcpSocket socket(fd, peer);  // owns fd from here on, so every throw below closes it
  set_nonblocking(fd);
  if (::connect(fd, ai.ai_addr, ai.ai_addrlen) < 0) {
    if (errno != EINPROGRESS) {
      fail("connect to", peer, errno);
    }
    if (wait_for(fd, POLLOUT, deadline, "connect to", peer) == 0) {
      throw SocketError("connect to " + peer + ": timed out after " +
                        std::to_string(timeout.count()) + " ms");
    }
    int err = 0;
    socklen_t len = sizeof err;
    if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) < 0) {
      err = errno;
    }
    if (err != 0) {
      fail("connect to", peer, err);
    }
  }
  set_nodelay(fd);
  return socket;
}

}  // namespace

TcpSocket::TcpSocket(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}

TcpSocket::TcpSocket(TcpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), peer_(std::move(other.peer_)) {}

TcpSocket& TcpSocket::operator=(TcpSocket&& other) noexcept {
  if (this != &other) {
    close_fd(fd_);
    fd_ = std::exchange(other.fd_, -1);
    peer_ = std::move(other.peer_);
  }
  return *this;
}

TcpSocket::~TcpSocket() {
  close_fd(fd_);
}

TcpSocket TcpSocket::connect(const std::string& host, std::uint16_t port,
                             std::chrono::milliseconds timeout) {
  const std::string peer = host + ":" + std::to_string(port);
  const Clock::time_point deadline = Clock::now() + timeout;

  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_protocol = IPPROTO_TCP;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int gai = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found);
  if (gai != 0) {
    throw SocketError("cannot resolve " + peer + ": " + ::gai_strerror(gai));
  }
  const std::unique_ptr<addrinfo, void (*)(addrinfo*)> owner(found, ::freeaddrinfo);

  // Try each resolved address (e.g. IPv6 then IPv4) until one connects or time runs out.
  std::optional<SocketError> last_error;
  for (const addrinfo* ai = found; ai != nullptr; ai = ai->ai_next) {
    if (last_error && Clock::now() >= deadline) {
      break;
    }
    try {
      return connect_one(*ai, peer, deadline, timeout);
    } catch (const SocketError& e) {
      last_error = e;
    }
  }
  if (last_error) {
    throw *last_error;
  }
  throw SocketError("connect to " + peer + ": no address");
}

void TcpSocket::send_all(ByteSpan data, std::chrono::milliseconds timeout) {
  if (fd_ < 0) {
    throw SocketError("send on a closed socket (peer " + peer_ + ")");
  }
  const Clock::time_point deadline = Clock::now() + timeout;
  std::size_t sent = 0;
  while (sent < data.size()) {
    // MSG_NOSIGNAL: a vanished peer must become an exception, not a SIGPIPE.
    const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (wait_for(fd_, POLLOUT, deadline, "send to", peer_) == 0) {
        throw SocketError("send to " + peer_ + ": timed out after " +
                          std::to_string(timeout.count()) + " ms with " +
                          std::to_string(data.size() - sent) + " bytes unsent");
      }
      continue;
    }
    fail("send to", peer_, errno);
  }
}

std::size_t TcpSocket::receive(std::uint8_t* buffer, std::size_t capacity,
                               std::chrono::milliseconds timeout) {
  return receive_until(buffer, capacity, Clock::now() + timeout);
}

std::size_t TcpSocket::receive_until(std::uint8_t* buffer, std::size_t capacity,
                                     Clock::time_point deadline) {
  if (fd_ < 0) {
    throw SocketError("receive on a closed socket (peer " + peer_ + ")");
  }
  if (capacity == 0) {
    return 0;
  }
  while (true) {
    const ssize_t n = ::recv(fd_, buffer, capacity, 0);
    if (n > 0) {
      return static_cast<std::size_t>(n);
    }
    if (n == 0) {
      throw SocketError("connection closed by peer " + peer_);
    }
    if (errno == EINTR) {
      continue;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      fail("receive from", peer_, errno);
    }
    if (wait_for(fd_, POLLIN, deadline, "receive from", peer_) == 0) {
      return 0;
    }
  }
}

void TcpSocket::shutdown() {
  if (fd_ >= 0) {
    ::shutdown(fd_, SHUT_RDWR);
  }
}

void TcpSocket::close() {
  close_fd(fd_);
}

TcpListener::TcpListener(TcpListener&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), port_(other.port_) {}

TcpListener& TcpListener::operator=(TcpListener&& other) noexcept {
  if (this != &other) {
    close_fd(fd_);
    fd_ = std::exchange(other.fd_, -1);
    port_ = other.port_;
  }
  return *this;
}

TcpListener::~TcpListener() {
  close_fd(fd_);
}

TcpListener TcpListener::bind_loopback(std::uint16_t port) {
  const std::string where = "127.0.0.1:" + std::to_string(port);
  TcpListener listener;
  listener.fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener.fd_ < 0) {
    fail("socket for", where, errno);
  }
  const int one = 1;
  ::setsockopt(listener.fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // The sockets API takes sockaddr*; sockaddr_in is layout-compatible by design.
  if (::bind(listener.fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    fail("bind", where, errno);
  }
  if (::listen(listener.fd_, 8) < 0) {
    fail("listen on", where, errno);
  }
  socklen_t len = sizeof addr;
  if (::getsockname(listener.fd_, reinterpret_cast<sockaddr*>(&addr), &len) < 0) {
    fail("getsockname of", where, errno);
  }
  listener.port_ = ntohs(addr.sin_port);
  set_nonblocking(listener.fd_);
  return listener;
}

std::optional<TcpSocket> TcpListener::accept(std::chrono::milliseconds timeout) {
  const std::string where = "127.0.0.1:" + std::to_string(port_);
  if (fd_ < 0) {
    throw SocketError("accept on a closed listener " + where);
  }
  const Clock::time_point deadline = Clock::now() + timeout;
  while (true) {
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    const int fd =
        ::accept4(fd_, reinterpret_cast<sockaddr*>(&addr), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd >= 0) {
      char text[INET_ADDRSTRLEN] = {};
      ::inet_ntop(AF_INET, &addr.sin_addr, text, sizeof text);
      TcpSocket socket(fd, std::string(text) + ":" + std::to_string(ntohs(addr.sin_port)));
      set_nodelay(fd);
      return socket;
    }
    if (errno == EINTR || errno == ECONNABORTED) {
      continue;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      fail("accept on", where, errno);
    }
    if (wait_for(fd_, POLLIN, deadline, "accept on", where) == 0) {
      return std::nullopt;
    }
  }
}

void TcpListener::close() {
  close_fd(fd_);
}

}  // namespace wabench::rtde
