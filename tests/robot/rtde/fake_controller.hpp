#pragma once
// In-test loopback fake of a UR controller's RTDE server, built from the same package layer as
// the client. Binds 127.0.0.1 port 0, serves one client on its own thread, and lets the test
// inject packages and wait for events through condition variables (no sleeps, no fixed ports).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/rtde/socket.hpp"

namespace wabench::rtde::test {

/// Behaviour of the fake controller, fixed before it starts.
struct FakeControllerConfig {
  /// Output fields it knows (anything else is NOT_FOUND).
  std::map<std::string, FieldType> outputs{{"timestamp", FieldType::kDouble},
                                           {"actual_q", FieldType::kVector6d},
                                           {"actual_TCP_force", FieldType::kVector6d},
                                           {"robot_mode", FieldType::kInt32},
                                           {"runtime_state", FieldType::kUint32}};
  /// Input fields it knows.
  std::map<std::string, FieldType> inputs{{"input_int_register_0", FieldType::kInt32},
                                          {"input_int_register_24", FieldType::kInt32},
                                          {"input_double_register_24", FieldType::kDouble},
                                          {"input_double_register_25", FieldType::kDouble}};
  /// Inputs reported IN_USE (as a fieldbus adapter would claim them).
  std::set<std::string> inputs_in_use{"input_int_register_0"};
  bool accept_version = true;              ///< answer REQUEST_PROTOCOL_VERSION with accepted
  bool accept_start = true;                ///< answer START with accepted (if a recipe exists)
  bool data_before_start_reply = false;    ///< send one data package before the START reply
  bool text_before_version_reply = false;  ///< send a TEXT_MESSAGE before the 'v' reply
  bool ignore_start = false;               ///< never answer START (client must time out)
  int packages_after_start = 0;            ///< data packages streamed right after the START reply
  UrcontrolVersionReply version{5, 11, 4, 1234};  ///< reported controller version
};

/// Fake RTDE server on a thread. Thread-safe public interface.
class FakeController {
 public:
  /// Binds the listener and starts serving.
  explicit FakeController(FakeControllerConfig config = {});
  /// Stops the thread and closes sockets.
  ~FakeController();
  FakeController(const FakeController&) = delete;
  FakeController& operator=(const FakeController&) = delete;

  /// Port the fake listens on.
  std::uint16_t port() const { return port_; }
  /// Sends raw bytes to the connected client (waits up to 2 s for a client).
  void send_raw(const std::vector<std::uint8_t>& bytes);
  /// Sends an output data package with the client's current output recipe.
  void send_data(const std::vector<Value>& values);
  /// Values of the i-th data package streamed after START (timestamp = 0.002 * i, ...).
  static std::vector<Value> stream_values(const Recipe& recipe, int i);
  /// Waits for the next input data package from the client; nullopt on timeout.
  std::optional<std::vector<Value>> wait_input(std::chrono::milliseconds timeout);
  /// Waits until the client closed the connection; false on timeout.
  bool wait_disconnected(std::chrono::milliseconds timeout);
  /// First error the server thread hit (empty if none): a protocol bug on the client side.
  std::string error();

 private:
  void run();
  void handle(ByteSpan package);
  void send_locked(const std::vector<std::uint8_t>& bytes);

  FakeControllerConfig config_;
  TcpListener listener_;
  std::uint16_t port_ = 0;
  std::thread thread_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable cv_;
  bool stop_ = false;
  bool connected_ = false;
  bool disconnected_ = false;
  std::optional<TcpSocket> socket_;
  std::optional<Recipe> output_recipe_;
  std::vector<Recipe> input_recipes_;
  std::deque<std::vector<Value>> inputs_;
  std::string error_;
};

}  // namespace wabench::rtde::test
