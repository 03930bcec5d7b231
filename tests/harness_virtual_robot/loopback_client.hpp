#pragma once
// The RTDE client options of the tests that talk to a virtual UR5e on loopback: short timeouts,
// so a server that does not answer fails the test in seconds.

#include <chrono>

#include "robot/rtde/client.hpp"

namespace wabench::harness::test {

inline rtde::ClientOptions loopback_client_options() {
  using namespace std::chrono_literals;
  rtde::ClientOptions options;
  options.connect_timeout = 2s;
  options.reply_timeout = 2s;
  options.send_timeout = 1s;
  return options;
}

}  // namespace wabench::harness::test
