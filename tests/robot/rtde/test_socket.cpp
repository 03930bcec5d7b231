#include <gtest/gtest.h>

#include <future>

#include "robot/rtde/socket.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

TEST(Socket, LoopbackConnectSendReceive) {
  TcpListener listener = TcpListener::bind_loopback();
  ASSERT_NE(listener.port(), 0);
  auto accepted = std::async(std::launch::async, [&] { return listener.accept(2s); });
  TcpSocket client = TcpSocket::connect("127.0.0.1", listener.port(), 2s);
  std::optional<TcpSocket> server = accepted.get();
  ASSERT_TRUE(server);
  EXPECT_NE(client.peer().find(std::to_string(listener.port())), std::string::npos);

  const Bytes message = test::hex("00 05 56 00 02");
  client.send_all(message, 1s);
  Bytes got;
  std::array<std::uint8_t, 16> buf{};
  while (got.size() < message.size()) {
    const std::size_t n = server->receive(buf.data(), buf.size(), 2s);
    ASSERT_GT(n, 0U);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  EXPECT_EQ(got, message);
}

TEST(Socket, ReceiveTimesOutWithZero) {
  TcpListener listener = TcpListener::bind_loopback();
  auto accepted = std::async(std::launch::async, [&] { return listener.accept(2s); });
  TcpSocket client = TcpSocket::connect("localhost", listener.port(), 2s);
  auto server = accepted.get();
  ASSERT_TRUE(server);
  std::array<std::uint8_t, 4> buf{};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(client.receive(buf.data(), buf.size(), 30ms), 0U);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
}

TEST(Socket, PeerCloseIsAnError) {
  TcpListener listener = TcpListener::bind_loopback();
  auto accepted = std::async(std::launch::async, [&] { return listener.accept(2s); });
  TcpSocket client = TcpSocket::connect("127.0.0.1", listener.port(), 2s);
  accepted.get()->close();
  std::array<std::uint8_t, 4> buf{};
  try {
    client.receive(buf.data(), buf.size(), 2s);
    FAIL();
  } catch (const SocketError& e) {
    EXPECT_NE(std::string(e.what()).find("closed by peer"), std::string::npos) << e.what();
  }
}

TEST(Socket, AcceptTimesOut) {
  TcpListener listener = TcpListener::bind_loopback();
  EXPECT_FALSE(listener.accept(20ms));
}

TEST(Socket, ConnectRefusedNamesHostPortAndErrno) {
  std::uint16_t port = 0;
  {
    TcpListener probe = TcpListener::bind_loopback();  // a port nobody listens on afterwards
    port = probe.port();
  }
  try {
    TcpSocket::connect("127.0.0.1", port, 1s);
    FAIL();
  } catch (const SocketError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << what;
    EXPECT_NE(what.find("refused"), std::string::npos) << what;
  }
}

TEST(Socket, UnresolvableHost) {
  EXPECT_THROW(TcpSocket::connect("no-such-host.invalid", 30004, 1s), SocketError);
}

TEST(Socket, ClosedSocketOperationsThrow) {
  TcpSocket s;
  EXPECT_FALSE(s.is_open());
  std::array<std::uint8_t, 1> buf{};
  EXPECT_THROW(s.send_all(ByteSpan(buf), 1ms), SocketError);
  EXPECT_THROW(s.receive(buf.data(), 1, 1ms), SocketError);
}

TEST(Socket, MoveTransfersOwnership) {
  TcpListener listener = TcpListener::bind_loopback();
  const std::uint16_t port = listener.port();
  TcpListener moved = std::move(listener);
  EXPECT_FALSE(
      listener.is_open());  // NOLINT(bugprone-use-after-move): checking the moved-from state
  EXPECT_TRUE(moved.is_open());
  EXPECT_EQ(moved.port(), port);
}

}  // namespace
}  // namespace wabench::rtde
