#include "robot/rtde/client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <utility>

namespace wabench::rtde {
namespace {

constexpr std::size_t kReceiveChunk = 16384;

void log_to_stderr(const TextMessage& msg) {
  std::cerr << "[RTDE " << level_name(msg.level) << "] " << msg.source << ": " << msg.message
            << '\n';
}

void check_names(const std::vector<std::string>& names, const char* call) {
  if (names.empty()) {
    throw std::invalid_argument(std::string(call) + ": no field names given");
  }
  for (const std::string& name : names) {
    if (name.empty() || name.find(',') != std::string::npos) {
      throw std::invalid_argument(std::string(call) + ": field name \"" + name +
                                  "\" is empty or contains a comma");
    }
  }
}

}  // namespace

RtdeClient::RtdeClient(ClientOptions options)
    : options_(options), framer_(options.max_package_size), recv_buf_(kReceiveChunk) {}

void RtdeClient::connect(const std::string& host, std::uint16_t port) {
  disconnect();
  socket_ = TcpSocket::connect(host, port, options_.connect_timeout);
  send_buf_.clear();
  ProtocolVersionRequest{kProtocolVersion}.encode(send_buf_);
  if (!ProtocolVersionReply::decode(request(PackageType::kRequestProtocolVersion)).accepted) {
    const std::string where = peer();
    disconnect();
    throw RequestRefused("controller at " + where + " does not accept RTDE protocol version " +
                         std::to_string(kProtocolVersion));
  }
}

void RtdeClient::disconnect() {
  socket_.close();
  framer_.reset();
  output_recipe_.reset();
  input_recipes_.clear();
  pending_.clear();
  running_ = false;
}

ControllerVersion RtdeClient::controller_version() {
  require_connected("controller_version()");
  send_buf_.clear();
  UrcontrolVersionRequest{}.encode(send_buf_);
  return UrcontrolVersionReply::decode(request(PackageType::kGetUrcontrolVersion));
}

Recipe RtdeClient::setup_outputs(double frequency_hz, const std::vector<std::string>& names) {
  require_connected("setup_outputs()");
  if (!std::isfinite(frequency_hz) || frequency_hz <= 0.0 ||
      frequency_hz > options_.max_frequency_hz) {
    throw std::invalid_argument("setup_outputs(): frequency_hz is " + std::to_string(frequency_hz) +
                                "; expected (0, " + std::to_string(options_.max_frequency_hz) +
                                "]");
  }
  check_names(names, "setup_outputs()");
  send_buf_.clear();
  SetupOutputsRequest{frequency_hz, names}.encode(send_buf_);
  const SetupOutputsReply reply =
      SetupOutputsReply::decode(request(PackageType::kControlPackageSetupOutputs));
  // Packages of an older recipe are meaningless now.
  pending_.clear();
  output_recipe_.reset();
  output_recipe_ =
      Recipe::from_setup_reply(RecipeDirection::kOutputs, reply.recipe_id, names, reply.types);
  return *output_recipe_;
}

Recipe RtdeClient::setup_inputs(const std::vector<std::string>& names) {
  require_connected("setup_inputs()");
  check_names(names, "setup_inputs()");
  send_buf_.clear();
  SetupInputsRequest{names}.encode(send_buf_);
  const SetupInputsReply reply =
      SetupInputsReply::decode(request(PackageType::kControlPackageSetupInputs));
  Recipe recipe =
      Recipe::from_setup_reply(RecipeDirection::kInputs, reply.recipe_id, names, reply.types);
  for (Recipe& existing : input_recipes_) {
    if (existing.id() == recipe.id()) {
      existing = recipe;  // the controller reused the id: the new definition wins
      return recipe;
    }
  }
  input_recipes_.push_back(recipe);
  return recipe;
}

void RtdeClient::start() {
  require_connected("start()");
  send_buf_.clear();
  StartRequest{}.encode(send_buf_);
  if (!StartReply::decode(request(PackageType::kControlPackageStart)).accepted) {
    throw RequestRefused("controller at " + peer() +
                         " refused CONTROL_PACKAGE_START (is a valid output recipe set up, and "
                         "are all inputs free?)");
  }
  running_ = true;
}

void RtdeClient::pause() {
  require_connected("pause()");
  send_buf_.clear();
  PauseRequest{}.encode(send_buf_);
  if (!PauseReply::decode(request(PackageType::kControlPackagePause)).accepted) {
    throw RequestRefused("controller at " + peer() + " refused CONTROL_PACKAGE_PAUSE");
  }
  running_ = false;
}

void RtdeClient::send(const Recipe& recipe, const std::vector<Value>& values) {
  require_connected("send()");
  bool known = false;
  for (const Recipe& r : input_recipes_) {
    known = known || r.id() == recipe.id();
  }
  if (!known) {
    throw std::invalid_argument("send(): recipe id " + std::to_string(recipe.id()) +
                                " was not returned by setup_inputs()");
  }
  send_buf_.clear();
  recipe.encode(values, send_buf_);
  socket_.send_all(send_buf_, options_.send_timeout);
}

bool RtdeClient::receive(std::vector<Value>& values, std::chrono::milliseconds timeout) {
  return receive_until(values, Clock::now() + timeout);
}

bool RtdeClient::receive_until(std::vector<Value>& values, Clock::time_point deadline) {
  require_connected("receive()");
  if (!output_recipe_) {
    throw std::logic_error("receive() before setup_outputs()");
  }
  if (!pending_.empty()) {
    output_recipe_->decode(pending_.front(), values);
    pending_.pop_front();
    return true;
  }
  while (true) {
    while (const std::optional<ByteSpan> package = framer_.next()) {
      const PackageType type = package_type(*package);
      if (type == PackageType::kDataPackage) {
        output_recipe_->decode(*package, values);
        return true;
      }
      if (type != PackageType::kTextMessage) {
        throw ProtocolError("unexpected " + std::string(package_type_name(type)) +
                            " package from " + peer() + " while waiting for data");
      }
      log(*package);
    }
    if (!fill(deadline)) {
      return false;
    }
  }
}

std::optional<std::vector<Value>> RtdeClient::receive(std::chrono::milliseconds timeout) {
  std::vector<Value> values;
  if (!receive(values, timeout)) {
    return std::nullopt;
  }
  return values;
}

void RtdeClient::set_log_callback(LogCallback callback) {
  log_ = std::move(callback);
}

ByteSpan RtdeClient::request(PackageType type) {
  socket_.send_all(send_buf_, options_.send_timeout);
  const Clock::time_point deadline = Clock::now() + options_.reply_timeout;
  while (true) {
    while (const std::optional<ByteSpan> package = framer_.next()) {
      const PackageType got = package_type(*package);
      if (got == type) {
        // Copy out: the framer's view dies at the next feed().
        reply_buf_.assign(package->begin(), package->end());
        return reply_buf_;
      }
      if (got == PackageType::kTextMessage) {
        log(*package);
      } else if (got == PackageType::kDataPackage && output_recipe_) {
        pending_.push_back(package->to_vector());  // e.g. streamed before the START reply
      } else {
        throw ProtocolError("unexpected " + std::string(package_type_name(got)) + " package (" +
                            std::to_string(package->size()) + " bytes) from " + peer() +
                            " while waiting for the " + std::string(package_type_name(type)) +
                            " reply");
      }
    }
    if (!fill(deadline)) {
      throw TimeoutError("no " + std::string(package_type_name(type)) + " reply from " + peer() +
                         " within " + std::to_string(options_.reply_timeout.count()) + " ms");
    }
  }
}

bool RtdeClient::fill(Clock::time_point deadline) {
  const std::size_t n = socket_.receive_until(recv_buf_.data(), recv_buf_.size(), deadline);
  if (n == 0) {
    return Clock::now() < deadline;  // woke early without data: caller loops again
  }
  framer_.feed(ByteSpan{recv_buf_.data(), n});
  return true;
}

void RtdeClient::log(ByteSpan package) {
  const TextMessage msg = TextMessage::decode(package);
  if (log_) {
    log_(msg);
  } else {
    log_to_stderr(msg);
  }
}

void RtdeClient::require_connected(const char* call) const {
  if (!socket_.is_open()) {
    throw std::logic_error(std::string(call) + " while not connected");
  }
}

std::string RtdeClient::peer() const {
  return socket_.peer();
}

}  // namespace wabench::rtde
