// RtdeClient against the loopback FakeController: handshake, streaming, and every failure path.

#include <gtest/gtest.h>

#include "fake_controller.hpp"
#include "robot/rtde/client.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using namespace std::chrono_literals;
using test::FakeController;
using test::FakeControllerConfig;

const std::vector<std::string> kOutputs{"timestamp", "actual_q", "robot_mode", "runtime_state"};

ClientOptions fast_options() {
  ClientOptions options;
  options.connect_timeout = 2s;
  options.reply_timeout = 2s;  // generous: only the timeout test waits for it to expire
  return options;
}

// Collects text messages from the client's log callback.
struct LogSink {
  std::vector<TextMessage> messages;
  LogCallback callback() {
    return [this](const TextMessage& m) { messages.push_back(m); };
  }
};

TEST(RtdeClient, FullHandshakeStartStreamPause) {
  FakeControllerConfig config;
  config.packages_after_start = 25;
  FakeController fake(config);
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  EXPECT_TRUE(client.is_connected());

  const ControllerVersion version = client.controller_version();
  EXPECT_EQ(version.major, 5U);
  EXPECT_EQ(version.minor, 11U);
  EXPECT_EQ(version.bugfix, 4U);
  EXPECT_EQ(version.build, 1234U);

  const Recipe out = client.setup_outputs(500.0, kOutputs);
  EXPECT_EQ(out.id(), 1);
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(out.fields()[1].type, FieldType::kVector6d);
  EXPECT_EQ(out.fields()[3].type, FieldType::kUint32);
  ASSERT_NE(client.output_recipe(), nullptr);

  const Recipe in = client.setup_inputs({"input_double_register_24", "input_int_register_24"});
  EXPECT_EQ(in.id(), 1);
  EXPECT_EQ(in.fields()[0].type, FieldType::kDouble);
  const Recipe in2 = client.setup_inputs({"input_double_register_25"});
  EXPECT_EQ(in2.id(), 2);  // the controller's id is used, not a client-side count
  EXPECT_EQ(client.input_recipes().size(), 2U);

  client.start();
  EXPECT_TRUE(client.is_running());
  std::vector<Value> values;
  for (int i = 0; i < config.packages_after_start; ++i) {
    ASSERT_TRUE(client.receive(values, 2s)) << "package " << i;
    EXPECT_DOUBLE_EQ(std::get<double>(values[0]), 0.002 * i);
    using Vector6d = std::array<double, 6>;
    EXPECT_DOUBLE_EQ(std::get<Vector6d>(values[1])[0], 0.1 * i);
    EXPECT_EQ(std::get<std::int32_t>(values[2]), 7);
    EXPECT_EQ(std::get<std::uint32_t>(values[3]), 2U);
  }

  client.send(in, {0.25, std::int32_t{-3}});
  const auto got = fake.wait_input(2s);
  ASSERT_TRUE(got);
  EXPECT_EQ(std::get<double>((*got)[0]), 0.25);
  EXPECT_EQ(std::get<std::int32_t>((*got)[1]), -3);

  client.pause();
  EXPECT_FALSE(client.is_running());
  client.disconnect();
  EXPECT_FALSE(client.is_connected());
  EXPECT_TRUE(fake.wait_disconnected(2s));
  EXPECT_EQ(fake.error(), "");
}

TEST(RtdeClient, VersionRefused) {
  FakeControllerConfig config;
  config.accept_version = false;
  FakeController fake(config);
  RtdeClient client(fast_options());
  try {
    client.connect("127.0.0.1", fake.port());
    FAIL();
  } catch (const RequestRefused& e) {
    EXPECT_NE(std::string(e.what()).find("protocol version 2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(client.is_connected());
}

TEST(RtdeClient, NotFoundOutputNamesTheField) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  try {
    client.setup_outputs(125.0, {"timestamp", "actual_qq"});
    FAIL();
  } catch (const SetupError& e) {
    EXPECT_EQ(e.not_found(), std::vector<std::string>{"actual_qq"});
    const std::string what = e.what();
    EXPECT_NE(what.find("NOT_FOUND 'actual_qq'"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown field"), std::string::npos) << what;
  }
  EXPECT_EQ(client.output_recipe(), nullptr);
  EXPECT_EQ(fake.error(), "");
}

TEST(RtdeClient, InUseInputNamesTheField) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  try {
    client.setup_inputs({"input_int_register_0", "input_double_register_24"});
    FAIL();
  } catch (const SetupError& e) {
    EXPECT_EQ(e.in_use(), std::vector<std::string>{"input_int_register_0"});
    EXPECT_TRUE(e.not_found().empty());
    const std::string what = e.what();
    EXPECT_NE(what.find("IN_USE 'input_int_register_0'"), std::string::npos) << what;
    EXPECT_NE(what.find("fieldbus"), std::string::npos) << what;
  }
  EXPECT_TRUE(client.input_recipes().empty());
}

TEST(RtdeClient, StartRefused) {
  FakeControllerConfig config;
  config.accept_start = false;
  FakeController fake(config);
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, {"timestamp"});
  try {
    client.start();
    FAIL();
  } catch (const RequestRefused& e) {
    EXPECT_NE(std::string(e.what()).find("CONTROL_PACKAGE_START"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(client.is_running());
}

TEST(RtdeClient, StartWithoutOutputRecipeIsRefusedByTheController) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  EXPECT_THROW(client.start(), RequestRefused);
}

TEST(RtdeClient, TextMessageReachesTheLogCallback) {
  FakeControllerConfig config;
  config.text_before_version_reply = true;
  FakeController fake(config);
  RtdeClient client(fast_options());
  LogSink sink;
  client.set_log_callback(sink.callback());
  client.connect("127.0.0.1", fake.port());
  EXPECT_EQ(client.controller_version().major, 5U);  // the text before the reply is not a reply
  ASSERT_EQ(sink.messages.size(), 1U);
  EXPECT_EQ(sink.messages[0].message, "version requested");
  EXPECT_EQ(sink.messages[0].source, "FakeController");
  EXPECT_EQ(sink.messages[0].level, MessageLevel::kInfo);

  // And while streaming: a text message between data packages.
  client.setup_outputs(500.0, {"timestamp"});
  client.start();
  std::vector<std::uint8_t> bytes;
  TextMessage{"protective stop", "Safety", MessageLevel::kError}.encode(bytes);
  fake.send_raw(bytes);
  fake.send_data({1.0});
  std::vector<Value> values;
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_EQ(std::get<double>(values[0]), 1.0);
  ASSERT_EQ(sink.messages.size(), 2U);
  EXPECT_EQ(sink.messages[1].message, "protective stop");
  EXPECT_EQ(sink.messages[1].level, MessageLevel::kError);
}

TEST(RtdeClient, ReceiveTimesOutCleanlyWhenNothingArrives) {
  FakeController fake;  // streams nothing after START
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, kOutputs);
  client.start();
  std::vector<Value> values;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(client.receive(values, 50ms));
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_GE(elapsed, 50ms);
  EXPECT_LT(elapsed, 1s);
  EXPECT_FALSE(client.receive(10ms));
  // Still usable afterwards.
  fake.send_data(FakeController::stream_values(*client.output_recipe(), 3));
  const auto got = client.receive(2s);
  ASSERT_TRUE(got);
  EXPECT_DOUBLE_EQ(std::get<double>((*got)[0]), 0.006);
}

TEST(RtdeClient, DataBeforeStartReplyIsNotLost) {
  FakeControllerConfig config;
  config.data_before_start_reply = true;
  config.packages_after_start = 2;
  FakeController fake(config);
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, kOutputs);
  client.start();
  EXPECT_GE(client.pending_packages(), 1U);
  std::vector<Value> values;
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_EQ(std::get<double>(values[0]), 42.0);  // the early package comes first
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_EQ(std::get<double>(values[0]), 0.0);
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_EQ(std::get<double>(values[0]), 0.002);
  EXPECT_EQ(client.pending_packages(), 0U);
}

TEST(RtdeClient, ReplyTimeoutIsATimeoutError) {
  FakeControllerConfig config;
  config.ignore_start = true;
  FakeController fake(config);
  ClientOptions options = fast_options();
  options.reply_timeout = 50ms;
  RtdeClient client(options);
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, {"timestamp"});
  try {
    client.start();
    FAIL();
  } catch (const TimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find("CONTROL_PACKAGE_START"), std::string::npos) << e.what();
  }
}

TEST(RtdeClient, PackageSplitAcrossWritesIsReassembled) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  const Recipe recipe = client.setup_outputs(500.0, kOutputs);
  client.start();
  std::vector<std::uint8_t> bytes;
  recipe.encode(FakeController::stream_values(recipe, 7), bytes);
  recipe.encode(FakeController::stream_values(recipe, 8), bytes);
  const auto cut = static_cast<std::ptrdiff_t>(bytes.size() / 2 + 3);
  fake.send_raw({bytes.begin(), bytes.begin() + cut});
  fake.send_raw({bytes.begin() + cut, bytes.end()});
  std::vector<Value> values;
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_DOUBLE_EQ(std::get<double>(values[0]), 0.014);
  ASSERT_TRUE(client.receive(values, 2s));
  EXPECT_DOUBLE_EQ(std::get<double>(values[0]), 0.016);
}

TEST(RtdeClient, UnexpectedPackageWhileStreamingIsAProtocolError) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, {"timestamp"});
  client.start();
  std::vector<std::uint8_t> bytes;
  UrcontrolVersionReply{1, 2, 3, 4}.encode(bytes);
  fake.send_raw(bytes);
  std::vector<Value> values;
  EXPECT_THROW(client.receive(values, 2s), ProtocolError);
}

TEST(RtdeClient, WrongRecipeIdIsAProtocolError) {
  FakeController fake;
  RtdeClient client(fast_options());
  client.connect("127.0.0.1", fake.port());
  client.setup_outputs(500.0, {"timestamp"});
  client.start();
  std::vector<std::uint8_t> bytes;
  Recipe(9, {{"timestamp", FieldType::kDouble}}).encode({1.0}, bytes);
  fake.send_raw(bytes);
  std::vector<Value> values;
  EXPECT_THROW(client.receive(values, 2s), ProtocolError);
}

TEST(RtdeClient, ArgumentAndOrderChecks) {
  FakeController fake;
  RtdeClient client(fast_options());
  std::vector<Value> values;
  EXPECT_THROW(client.controller_version(), std::logic_error);
  EXPECT_THROW(client.receive(values, 1ms), std::logic_error);
  client.connect("127.0.0.1", fake.port());
  EXPECT_THROW(client.receive(values, 1ms), std::logic_error);  // no output recipe yet
  EXPECT_THROW(client.setup_outputs(0.0, {"timestamp"}), std::invalid_argument);
  EXPECT_THROW(client.setup_outputs(501.0, {"timestamp"}), std::invalid_argument);
  EXPECT_THROW(client.setup_outputs(500.0, {}), std::invalid_argument);
  EXPECT_THROW(client.setup_outputs(500.0, {"a,b"}), std::invalid_argument);
  const Recipe stranger(77, {{"input_double_register_24", FieldType::kDouble}});
  EXPECT_THROW(client.send(stranger, {1.0}), std::invalid_argument);
  const Recipe in = client.setup_inputs({"input_double_register_24"});
  EXPECT_THROW(client.send(in, {std::int32_t{1}}), std::invalid_argument);
  EXPECT_NO_THROW(client.send(in, {1.0}));
  ASSERT_TRUE(fake.wait_input(2s));
  EXPECT_EQ(fake.error(), "");
}

TEST(RtdeClient, ConnectToNothingIsASocketError) {
  std::uint16_t port = 0;
  {
    const TcpListener probe = TcpListener::bind_loopback();
    port = probe.port();
  }
  RtdeClient client(fast_options());
  EXPECT_THROW(client.connect("127.0.0.1", port), SocketError);
  EXPECT_FALSE(client.is_connected());
}

}  // namespace
}  // namespace wabench::rtde
