// The virtual UR5e's RTDE connections: the accept thread, one thread per client draining its
// socket and answering its requests (version, setup, start, pause, input packages), and the
// send path shared with the cycle (never blocking under the lock, a slow client dropped).
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <utility>

#include "robot/rtde/framing.hpp"
#include "robot/runner/realtime.hpp"
#include "server_impl.hpp"

namespace wabench::harness {
namespace {

using rtde::ByteSpan;
using rtde::FieldType;
using rtde::PackageType;
using server::kMaxFrequency_hz;
using server::kPoll;
using server::kSource;

constexpr std::size_t kMaxTextBytes = 255;

std::string truncated(std::string s) {
  if (s.size() > kMaxTextBytes) {
    s.resize(kMaxTextBytes);
  }
  return s;
}

// True once the peer has closed or reset the connection as far as the kernel knows now, whether
// or not the session thread has read the end of stream yet. A client's close reaches us before
// anything it sends on a later connection.
bool peer_hung_up(const rtde::TcpSocket& socket) {
  if (!socket.is_open()) {
    return true;
  }
  pollfd p{socket.fd(), POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR | POLLNVAL)) != 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Sending, under the lock

void VirtualUr5eServer::Impl::flush_locked(Session& s, Clock::time_point now) {
  while (!s.closing && s.send.out_sent < s.send.out.size()) {
    // Never block under the lock: a full socket keeps its bytes for the next cycle.
    const ssize_t n = ::send(s.socket.fd(), s.send.out.data() + s.send.out_sent,
                             s.send.out.size() - s.send.out_sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      s.send.out_sent += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      break;
    } else {
      // The peer is gone; the session thread sees it on its next receive.
      close_session_locked(s);
    }
  }
  if (s.send.out_sent >= s.send.out.size()) {
    s.send.out.clear();  // keeps its capacity
    s.send.out_sent = 0;
    s.send.blocked = false;
    return;
  }
  if (!s.send.blocked) {
    s.send.blocked = true;
    s.send.blocked_since = now;
  } else if (now - s.send.blocked_since > options_.slow_client_timeout && !s.closing) {
    log("client " + s.socket.peer() + " stopped reading; disconnecting it");
    close_session_locked(s);
  }
}

void VirtualUr5eServer::Impl::send_locked(Session& s, const std::vector<std::uint8_t>& bytes) {
  if (s.closing) {
    return;
  }
  s.send.out.insert(s.send.out.end(), bytes.begin(), bytes.end());
  flush_locked(s, Clock::now());
}

void VirtualUr5eServer::Impl::broadcast_text_locked(const std::string& message,
                                                    rtde::MessageLevel level) {
  std::vector<std::uint8_t> bytes;
  rtde::TextMessage{truncated(message), kSource, level}.encode(bytes);
  for (const auto& s : sessions_) {
    send_locked(*s, bytes);
  }
}

// Every way a session ends goes through here, under the lock: its inputs are released and its
// stream stops before the socket is shut down, so a client that sees the close and connects
// again finds its registers free. The session thread wakes on the shutdown and finishes.
void VirtualUr5eServer::Impl::close_session_locked(Session& s) {
  for (auto it = inputs_.owner.begin(); it != inputs_.owner.end();) {
    it = it->second == s.id ? inputs_.owner.erase(it) : std::next(it);
  }
  if (s.outputs.started) {
    s.outputs.started = false;
    --stats_.streaming_clients;
  }
  s.closing = true;
  s.socket.shutdown();
}

// Closes the sessions whose client has closed its end but whose thread has not yet read it (it
// may not have run since): their registers must not stay claimed by a connection that is gone.
void VirtualUr5eServer::Impl::close_hung_up_sessions_locked(const Session& except) {
  for (const auto& other : sessions_) {
    if (other.get() != &except && !other->closing && peer_hung_up(other->socket)) {
      close_session_locked(*other);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// RTDE connections

void VirtualUr5eServer::Impl::rtde_accept_loop() {
  while (!stop_) {
    std::optional<rtde::TcpSocket> accepted;
    try {
      accepted = rtde_listener_.accept(kPoll);
    } catch (const rtde::SocketError& e) {
      log(std::string("RTDE accept failed: ") + e.what());
    }
    reap_sessions(false);
    if (!accepted) {
      continue;
    }
    auto session = std::make_shared<Session>();
    session->socket = std::move(*accepted);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      session->id = next_session_id_++;
      sessions_.push_back(session);
      stats_.rtde_clients = static_cast<int>(sessions_.size());
      if (stop_) {
        close_session_locked(*session);
      }
    }
    Session* raw = session.get();
    session->thread = std::thread([this, raw] { session_loop(*raw); });
    cv_.notify_all();
  }
  reap_sessions(true);
}

void VirtualUr5eServer::Impl::reap_sessions(bool all) {
  std::vector<std::shared_ptr<Session>> finished;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      if (all || (*it)->done) {
        finished.push_back(*it);
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
    stats_.rtde_clients = static_cast<int>(sessions_.size());
  }
  for (const auto& s : finished) {
    if (s->thread.joinable()) {
      s->thread.join();
    }
  }
}

void VirtualUr5eServer::Impl::session_loop(Session& s) {
  // Inputs take effect in the cycle they arrive: their thread must not wait for a time slice.
  runner::set_realtime_priority(options_.realtime_priority);
  rtde::Framer framer;
  std::array<std::uint8_t, 16384> buf{};
  try {
    while (!stop_) {
      const std::size_t n = s.socket.receive(buf.data(), buf.size(), kPoll);
      if (n == 0) {
        continue;
      }
      framer.feed(ByteSpan{buf.data(), n});
      while (const std::optional<ByteSpan> package = framer.next()) {
        handle_package(s, *package);
      }
    }
  } catch (const rtde::SocketError&) {
    // Closed by the client, by disconnect_clients() or by stop(): a normal end.
  } catch (const std::exception& e) {
    log("dropping RTDE client " + s.socket.peer() + ": " + e.what());
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    close_session_locked(s);
    s.socket.close();
  }
  s.done = true;
  cv_.notify_all();
}

void VirtualUr5eServer::Impl::handle_package(Session& s, ByteSpan package) {
  s.receive.reply.clear();
  switch (rtde::package_type(package)) {
    case PackageType::kRequestProtocolVersion: {
      const auto request = rtde::ProtocolVersionRequest::decode(package);
      rtde::ProtocolVersionReply{request.version == rtde::kProtocolVersion}.encode(s.receive.reply);
      break;
    }
    case PackageType::kGetUrcontrolVersion:
      rtde::UrcontrolVersionRequest::decode(package);
      options_.version.encode(s.receive.reply);
      break;
    case PackageType::kTextMessage: {
      const auto message = rtde::TextMessage::decode(package);
      log("client " + s.socket.peer() + " says (" + rtde::level_name(message.level) + ", " +
          message.source + "): " + message.message);
      return;
    }
    case PackageType::kControlPackageSetupOutputs:
      setup_outputs(s, package);
      return;
    case PackageType::kControlPackageSetupInputs:
      setup_inputs(s, package);
      return;
    case PackageType::kControlPackageStart: {
      rtde::StartRequest::decode(package);
      const std::lock_guard<std::mutex> lock(mutex_);
      const bool ok = s.outputs.recipe.has_value() && !faults_.refuse_start;
      if (ok && !s.outputs.started && !s.closing) {
        s.outputs.started = true;
        s.outputs.countdown = 0;
        ++stats_.streaming_clients;
      }
      rtde::StartReply{ok}.encode(s.receive.reply);
      send_locked(s, s.receive.reply);
      cv_.notify_all();
      return;
    }
    case PackageType::kControlPackagePause: {
      rtde::PauseRequest::decode(package);
      const std::lock_guard<std::mutex> lock(mutex_);
      if (s.outputs.started) {
        s.outputs.started = false;
        --stats_.streaming_clients;
      }
      rtde::PauseReply{true}.encode(s.receive.reply);
      send_locked(s, s.receive.reply);
      cv_.notify_all();
      return;
    }
    case PackageType::kDataPackage:
      apply_inputs(s, package);
      return;
    default:
      throw rtde::ProtocolError("unknown package type " +
                                std::to_string(static_cast<unsigned>(rtde::package_type(package))));
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  send_locked(s, s.receive.reply);
}

void VirtualUr5eServer::Impl::setup_outputs(Session& s, ByteSpan package) {
  const auto request = rtde::SetupOutputsRequest::decode(package);
  rtde::SetupOutputsReply reply;
  reply.recipe_id = 1;
  std::vector<OutputField> fields;
  std::vector<rtde::RecipeField> recipe_fields;
  const bool rate_ok = std::isfinite(request.frequency_hz) && request.frequency_hz > 0.0 &&
                       request.frequency_hz <= kMaxFrequency_hz;
  const std::lock_guard<std::mutex> lock(mutex_);
  bool usable = rate_ok && !request.names.empty();
  for (const std::string& name : request.names) {
    std::optional<OutputField> f =
        find_output_field(name, {options_.version.major, options_.version.minor});
    if (!rate_ok || faults_.not_found_outputs.count(name) != 0) {
      f.reset();
    }
    if (!f) {
      reply.types.push_back(FieldType::kNotFound);
      usable = false;
      continue;
    }
    reply.types.push_back(f->type);
    fields.push_back(*f);
    recipe_fields.push_back({name, f->type});
  }
  if (!rate_ok) {
    // Recipe id 0 and every field NOT_FOUND: the client cannot use it; the text says why.
    reply.recipe_id = 0;
    rtde::TextMessage{truncated("output frequency " + std::to_string(request.frequency_hz) +
                                " Hz refused: must be in (0, 500]"),
                      kSource, rtde::MessageLevel::kError}
        .encode(s.receive.reply);
  }
  reply.encode(s.receive.reply);
  if (usable) {
    s.outputs.recipe.emplace(reply.recipe_id, std::move(recipe_fields));
    s.outputs.fields = std::move(fields);
    s.outputs.values = s.outputs.recipe->default_values();
    s.outputs.period_cycles =
        std::max(1, static_cast<int>(std::lround(kMaxFrequency_hz / request.frequency_hz)));
    s.outputs.countdown = 0;
  } else {
    // An unusable recipe cannot be started; a running stream stops.
    s.outputs.recipe.reset();
    if (s.outputs.started) {
      s.outputs.started = false;
      --stats_.streaming_clients;
    }
  }
  send_locked(s, s.receive.reply);
}

void VirtualUr5eServer::Impl::setup_inputs(Session& s, ByteSpan package) {
  const auto request = rtde::SetupInputsRequest::decode(package);
  rtde::SetupInputsReply reply;
  std::vector<InputField> fields;
  std::vector<rtde::RecipeField> recipe_fields;
  const std::lock_guard<std::mutex> lock(mutex_);
  close_hung_up_sessions_locked(s);
  // A closing session claims nothing: its registers were released when it was closed.
  bool usable = !request.names.empty() && s.receive.next_input_id <= 255 && !s.closing;
  for (const std::string& name : request.names) {
    const std::optional<InputField> f = find_input_field(name);
    if (!f) {
      reply.types.push_back(FieldType::kNotFound);
      usable = false;
      continue;
    }
    const auto owner = inputs_.owner.find(name);
    const bool in_use = faults_.in_use_inputs.count(name) != 0 ||
                        (options_.fieldbus_owns_low_registers && is_fieldbus_input(*f)) ||
                        (owner != inputs_.owner.end() && owner->second != s.id);
    if (in_use) {
      reply.types.push_back(FieldType::kInUse);
      usable = false;
      continue;
    }
    reply.types.push_back(f->type);
    fields.push_back(*f);
    recipe_fields.push_back({name, f->type});
  }
  if (usable) {
    reply.recipe_id = static_cast<std::uint8_t>(s.receive.next_input_id++);
    for (const rtde::RecipeField& f : recipe_fields) {
      inputs_.owner[f.name] = s.id;
    }
    s.receive.input_recipes.push_back(
        {rtde::Recipe(reply.recipe_id, std::move(recipe_fields)), std::move(fields)});
  } else {
    reply.recipe_id = 0;
  }
  reply.encode(s.receive.reply);
  send_locked(s, s.receive.reply);
}

void VirtualUr5eServer::Impl::apply_inputs(Session& s, ByteSpan package) {
  const rtde::DataPackageView view = rtde::DataPackageView::decode(package);
  for (const server::InputRecipe& r : s.receive.input_recipes) {
    if (r.recipe.id() != view.recipe_id) {
      continue;
    }
    r.recipe.decode(package, s.receive.input_values);  // outside the lock: session-owned buffers
    const std::lock_guard<std::mutex> lock(mutex_);
    if (s.closing) {
      return;  // released: the registers may belong to another client by now
    }
    for (std::size_t i = 0; i < r.fields.size(); ++i) {
      apply_input(r.fields[i], s.receive.input_values[i], inputs_.registers);
    }
    ++stats_.inputs_received;
    return;
  }
  const std::string text =
      "DATA_PACKAGE for unknown input recipe " + std::to_string(view.recipe_id) + " ignored";
  log("client " + s.socket.peer() + ": " + text);
  std::vector<std::uint8_t> bytes;
  rtde::TextMessage{text, kSource, rtde::MessageLevel::kWarning}.encode(bytes);
  const std::lock_guard<std::mutex> lock(mutex_);
  send_locked(s, bytes);
}

}  // namespace wabench::harness
