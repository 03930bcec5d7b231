#include "fake_controller.hpp"

#include <array>

namespace wabench::rtde::test {

using namespace std::chrono_literals;

FakeController::FakeController(FakeControllerConfig config)
    : config_(std::move(config)), listener_(TcpListener::bind_loopback()), port_(listener_.port()) {
  thread_ = std::thread([this] { run(); });
}

FakeController::~FakeController() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    // Wake the server thread's poll() at once instead of waiting for its poll interval.
    if (socket_) {
      socket_->shutdown();
    }
  }
  thread_.join();
}

void FakeController::run() {
  try {
    std::optional<TcpSocket> accepted;
    while (!accepted) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) {
          return;
        }
      }
      accepted = listener_.accept(20ms);
    }
    TcpSocket* sock = nullptr;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      socket_ = std::move(accepted);
      sock = &*socket_;
      connected_ = true;
    }
    cv_.notify_all();
    Framer framer;
    std::array<std::uint8_t, 4096> buf{};
    while (true) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) {
          break;
        }
      }
      // Receiving needs no lock: only this thread receives, and send_all is serialised by mutex_.
      const std::size_t n = sock->receive(buf.data(), buf.size(), 20ms);
      if (n == 0) {
        continue;
      }
      framer.feed(ByteSpan{buf.data(), n});
      while (const auto package = framer.next()) {
        handle(*package);
      }
    }
  } catch (const SocketError& e) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!stop_ && std::string(e.what()).find("closed by peer") == std::string::npos) {
      error_ = e.what();
    }
  } catch (const std::exception& e) {
    const std::lock_guard<std::mutex> lock(mutex_);
    error_ = e.what();
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    disconnected_ = true;
  }
  cv_.notify_all();
}

void FakeController::handle(ByteSpan package) {
  std::unique_lock<std::mutex> lock(mutex_);
  std::vector<std::uint8_t> out;
  switch (package_type(package)) {
    case PackageType::kRequestProtocolVersion: {
      const auto req = ProtocolVersionRequest::decode(package);
      ProtocolVersionReply{config_.accept_version && req.version == kProtocolVersion}.encode(out);
      break;
    }
    case PackageType::kGetUrcontrolVersion:
      UrcontrolVersionRequest::decode(package);
      if (config_.text_before_version_reply) {
        TextMessage{"version requested", "FakeController", MessageLevel::kInfo}.encode(out);
      }
      config_.version.encode(out);
      break;
    case PackageType::kControlPackageSetupOutputs: {
      const auto req = SetupOutputsRequest::decode(package);
      SetupOutputsReply reply{1, {}};
      for (const std::string& name : req.names) {
        const auto it = config_.outputs.find(name);
        reply.types.push_back(it == config_.outputs.end() ? FieldType::kNotFound : it->second);
      }
      try {
        output_recipe_ =
            Recipe::from_setup_reply(RecipeDirection::kOutputs, 1, req.names, reply.types);
      } catch (const SetupError&) {
        output_recipe_.reset();  // like the controller: an unusable recipe cannot be started
      }
      reply.encode(out);
      break;
    }
    case PackageType::kControlPackageSetupInputs: {
      const auto req = SetupInputsRequest::decode(package);
      const auto id = static_cast<std::uint8_t>(input_recipes_.size() + 1);
      SetupInputsReply reply{id, {}};
      for (const std::string& name : req.names) {
        const auto it = config_.inputs.find(name);
        if (config_.inputs_in_use.count(name) != 0) {
          reply.types.push_back(FieldType::kInUse);
        } else {
          reply.types.push_back(it == config_.inputs.end() ? FieldType::kNotFound : it->second);
        }
      }
      try {
        input_recipes_.push_back(
            Recipe::from_setup_reply(RecipeDirection::kInputs, id, req.names, reply.types));
      } catch (const SetupError&) {
      }
      reply.encode(out);
      break;
    }
    case PackageType::kControlPackageStart: {
      StartRequest::decode(package);
      if (config_.ignore_start) {
        break;
      }
      const bool ok = config_.accept_start && output_recipe_;
      if (ok && config_.data_before_start_reply) {
        // Marker values the test can recognise: timestamp 42.
        std::vector<Value> early = stream_values(*output_recipe_, 0);
        early[0] = 42.0;
        output_recipe_->encode(early, out);
      }
      StartReply{ok}.encode(out);
      if (ok) {
        for (int i = 0; i < config_.packages_after_start; ++i) {
          output_recipe_->encode(stream_values(*output_recipe_, i), out);
        }
      }
      break;
    }
    case PackageType::kControlPackagePause:
      PauseRequest::decode(package);
      PauseReply{true}.encode(out);
      break;
    case PackageType::kDataPackage: {
      const DataPackageView view = DataPackageView::decode(package);
      for (const Recipe& r : input_recipes_) {
        if (r.id() != view.recipe_id) {
          continue;
        }
        std::vector<Value> values;
        r.decode(package, values);
        inputs_.push_back(std::move(values));
        lock.unlock();
        cv_.notify_all();
        return;
      }
      throw ProtocolError("fake controller: data package for unknown input recipe " +
                          std::to_string(view.recipe_id));
    }
    case PackageType::kTextMessage:
      TextMessage::decode(package);  // accepted and dropped, like a controller logging it
      break;
    default:
      throw ProtocolError("fake controller: unknown package type " +
                          std::to_string(static_cast<unsigned>(package_type(package))));
  }
  if (!out.empty()) {
    send_locked(out);
  }
}

void FakeController::send_locked(const std::vector<std::uint8_t>& bytes) {
  socket_->send_all(bytes, 2s);
}

void FakeController::send_raw(const std::vector<std::uint8_t>& bytes) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, 2s, [this] { return connected_; })) {
    throw std::runtime_error("fake controller: no client connected");
  }
  send_locked(bytes);
}

void FakeController::send_data(const std::vector<Value>& values) {
  std::vector<std::uint8_t> out;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!output_recipe_) {
      throw std::runtime_error("fake controller: no output recipe");
    }
    output_recipe_->encode(values, out);
  }
  send_raw(out);
}

std::vector<Value> FakeController::stream_values(const Recipe& recipe, int i) {
  std::vector<Value> values = recipe.default_values();
  for (std::size_t f = 0; f < recipe.size(); ++f) {
    const std::string& name = recipe.fields()[f].name;
    if (name == "timestamp") {
      values[f] = 0.002 * i;
    }
    if (name == "actual_q") {
      values[f] = std::array<double, 6>{0.1 * i, -1.57, 1.57, 0, 0, 0};
    }
    if (name == "robot_mode") {
      values[f] = std::int32_t{7};
    }
    if (name == "runtime_state") {
      values[f] = std::uint32_t{2};
    }
  }
  return values;
}

std::optional<std::vector<Value>> FakeController::wait_input(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [this] { return !inputs_.empty(); })) {
    return std::nullopt;
  }
  std::vector<Value> values = std::move(inputs_.front());
  inputs_.pop_front();
  return values;
}

bool FakeController::wait_disconnected(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return disconnected_; });
}

std::string FakeController::error() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace wabench::rtde::test
