#pragma once
// RTDE protocol-version-2 client for a UR controller (or the virtual UR5e).
//
// Sequence: connect() (TCP + version negotiation) -> setup_outputs() / setup_inputs() -> start()
// -> loop { receive(); send(); } -> pause() / disconnect(). Every call is bounded by a timeout.
//
// Robustness: data packages that arrive while a reply is awaited (the controller may stream
// before its START reply) are kept and returned by the next receive(), in order. TEXT_MESSAGE
// packages go to the log callback (stderr by default), never dropped. Any unexpected package
// type is a ProtocolError; after a ProtocolError or SocketError the connection is unusable, call
// disconnect().
//
// Throws: SocketError (network), TimeoutError (no reply), RequestRefused (version, START, PAUSE
// not accepted), SetupError (NOT_FOUND / IN_USE fields), ProtocolError (malformed bytes),
// std::invalid_argument (bad arguments), std::logic_error (calls out of order).
//
// Not thread-safe: use one instance from one thread. receive() and send() reuse internal buffers
// and do not allocate in steady state (the values vector is resized once).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "robot/rtde/field_type.hpp"
#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/rtde/socket.hpp"

namespace wabench::rtde {

/// Timeouts and limits of an RtdeClient.
struct ClientOptions {
  std::chrono::milliseconds connect_timeout{2000};  ///< TCP connect
  std::chrono::milliseconds reply_timeout{1000};    ///< each request/reply exchange
  std::chrono::milliseconds send_timeout{100};      ///< sending one package
  std::size_t max_package_size = kMaxPackageSize;   ///< larger incoming size fields are errors
  double max_frequency_hz = 500.0;                  ///< setup_outputs() limit (125 on CB3)
};

/// Controller software version as reported by GET_URCONTROL_VERSION.
using ControllerVersion = UrcontrolVersionReply;

/// Receives every TEXT_MESSAGE the controller sends.
using LogCallback = std::function<void(const TextMessage&)>;

/// RTDE client; see the file comment for sequence, errors and real-time behaviour.
class RtdeClient {
 public:
  /// Client with the given options; does not connect.
  explicit RtdeClient(ClientOptions options = {});

  /// Connects to host:port and negotiates protocol version 2; RequestRefused if declined.
  void connect(const std::string& host, std::uint16_t port = kDefaultPort);
  /// Closes the connection and forgets recipes and buffered packages.
  void disconnect();
  /// True between a successful connect() and disconnect().
  bool is_connected() const { return socket_.is_open(); }

  /// Asks for the controller software version.
  ControllerVersion controller_version();
  /// Sets up the output recipe (replacing any earlier one) streamed at `frequency_hz`; throws
  /// SetupError naming NOT_FOUND fields, std::invalid_argument for a bad rate or name.
  Recipe setup_outputs(double frequency_hz, const std::vector<std::string>& names);
  /// Sets up an input recipe and returns it (with the controller-assigned id) for send();
  /// throws SetupError naming NOT_FOUND / IN_USE fields.
  Recipe setup_inputs(const std::vector<std::string>& names);
  /// Starts streaming; RequestRefused if the controller declines.
  void start();
  /// Pauses streaming; RequestRefused if the controller declines.
  void pause();
  /// True after start() until pause() or disconnect().
  bool is_running() const { return running_; }

  /// Sends one input data package of `recipe` (from setup_inputs) carrying `values`.
  void send(const Recipe& recipe, const std::vector<Value>& values);
  /// Waits up to `timeout` for the next output data package and decodes it into `values`;
  /// returns false on timeout. Text messages arriving meanwhile go to the log callback.
  bool receive(std::vector<Value>& values, std::chrono::milliseconds timeout);
  /// The same, waiting until `deadline` (to the microsecond, for per-cycle deadlines).
  bool receive_until(std::vector<Value>& values, std::chrono::steady_clock::time_point deadline);
  /// Convenience form of receive(); nullopt on timeout. Allocates the returned vector.
  std::optional<std::vector<Value>> receive(std::chrono::milliseconds timeout);

  /// Replaces the TEXT_MESSAGE handler; an empty function restores the stderr default.
  void set_log_callback(LogCallback callback);
  /// Output recipe from the last setup_outputs(), or nullptr.
  const Recipe* output_recipe() const { return output_recipe_ ? &*output_recipe_ : nullptr; }
  /// Input recipes set up so far, in setup order.
  const std::vector<Recipe>& input_recipes() const { return input_recipes_; }
  /// Output data packages received before a reply and not yet returned by receive().
  std::size_t pending_packages() const { return pending_.size(); }

 private:
  using Clock = std::chrono::steady_clock;

  // Sends send_buf_, then waits for a package of `type`; returns a view of reply_buf_.
  ByteSpan request(PackageType type);
  // Reads from the socket into the framer until `deadline`; false on timeout.
  bool fill(Clock::time_point deadline);
  // Hands a text message package to the log callback.
  void log(ByteSpan package);
  void require_connected(const char* call) const;
  std::string peer() const;

  ClientOptions options_;
  TcpSocket socket_;
  Framer framer_;
  LogCallback log_;
  std::optional<Recipe> output_recipe_;
  std::vector<Recipe> input_recipes_;
  std::deque<std::vector<std::uint8_t>> pending_;  // early output data packages, oldest first
  std::vector<std::uint8_t> recv_buf_;
  std::vector<std::uint8_t> send_buf_;
  std::vector<std::uint8_t> reply_buf_;
  bool running_ = false;
};

}  // namespace wabench::rtde
