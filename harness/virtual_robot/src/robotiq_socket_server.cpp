#include "harness/virtual_robot/robotiq_socket_server.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "robot/gripper/robotiq_protocol.hpp"
#include "robot/rtde/socket.hpp"

namespace wabench::harness {
namespace {

using gripper::RobotiqRequest;
using gripper::RobotiqVar;

constexpr auto kPoll = std::chrono::milliseconds(20);  // how often idle threads look at stop_
constexpr auto kSendTimeout = std::chrono::milliseconds(1000);
constexpr int kPosHalf = 128;  // POS at or above: close
constexpr const char* kInvalidReply = "?\n";
// FLT codes of the Robotiq 2F status.
constexpr int kFaultActivationPending = 5;  // action delayed: activation not completed
constexpr int kFaultNotActivated = 7;       // the activation bit must be set first

// One client connection; `socket` is shut down by other threads only under Impl::mutex.
struct Connection {
  rtde::TcpSocket socket;
  std::thread thread;
  std::atomic<bool> done{false};
};

// The registers a client writes.
struct GripperRegisters {
  int act = 0;
  int gto = 0;
  int atr = 0;
  int ard = 0;
  int pos_request = 0;
  int speed = 255;
  int force = 255;
};

// The gripper's status registers and the motion they follow.
struct GripperStatus {
  int sta = gripper::kStaReset;
  int activation_left = 0;
  int fault = 0;
  int pre = 0;        // published with the snapshot
  int cycle_pre = 0;  // the request this cycle started with
  int obj = gripper::kObjMoving;
  int position = 0;
  bool motion = false;   // a request reached the simulation
  bool closing = false;  // ... and it closes
};

// Mailbox to the cycle thread: the latest motion request a client made.
struct CycleMailbox {
  bool pending = false;
  int pending_pos = 0;
  int pending_speed = 0;
  int pending_force = 0;
  RobotiqRequest request;  // the SET that asked for it
  RobotiqGoTo applied;     // the latest request that reached the simulation
};

}  // namespace

struct RobotiqSocketServer::Impl {
  Impl(RobotBackend& sim, RobotiqSocketServerOptions o)
      : simulation(sim),
        options(o),
        listener(rtde::TcpListener::bind_loopback(o.port)),
        bound_port(listener.port()) {
    accept_thread = std::thread([this] { accept_loop(); });
  }

  void accept_loop();
  void reap(bool all);
  void serve(Connection& c);
  std::string answer(std::string_view line);
  int register_value_locked(RobotiqVar var) const;
  bool write_register_locked(const gripper::SetPair& p);
  void stop_all();

  RobotBackend& simulation;
  const RobotiqSocketServerOptions options;
  rtde::TcpListener listener;
  const std::uint16_t bound_port;
  std::atomic<bool> stop{false};
  std::thread accept_thread;
  std::once_flag stopped;

  mutable std::mutex mutex;  // guards everything below
  std::vector<std::shared_ptr<Connection>> connections;
  long long answered = 0;
  GripperRegisters registers;  // what the clients write
  GripperStatus status;        // what the clients read
  CycleMailbox mailbox;        // a motion request for the cycle thread, the latest applied
};

void RobotiqSocketServer::Impl::accept_loop() {
  while (!stop) {
    std::optional<rtde::TcpSocket> accepted;
    try {
      accepted = listener.accept(kPoll);
    } catch (const rtde::SocketError&) {
      // Listener closed by stop(), or a transient accept error: look at stop and go on.
    }
    reap(false);
    if (!accepted) continue;
    auto c = std::make_shared<Connection>();
    c->socket = std::move(*accepted);
    {
      const std::lock_guard<std::mutex> lock(mutex);
      connections.push_back(c);
      if (stop) c->socket.shutdown();
    }
    Connection* raw = c.get();
    c->thread = std::thread([this, raw] { serve(*raw); });
  }
  reap(true);
}

void RobotiqSocketServer::Impl::reap(bool all) {
  std::vector<std::shared_ptr<Connection>> finished;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (auto it = connections.begin(); it != connections.end();) {
      if (all || (*it)->done) {
        if (all) (*it)->socket.shutdown();
        finished.push_back(*it);
        it = connections.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (const auto& c : finished) {
    if (c->thread.joinable()) c->thread.join();
  }
}

void RobotiqSocketServer::Impl::serve(Connection& c) {
  std::array<std::uint8_t, 512> buf{};
  std::string line;
  try {
    while (!stop) {
      const std::size_t n = c.socket.receive(buf.data(), buf.size(), kPoll);
      for (std::size_t i = 0; i < n; ++i) {
        const char ch = static_cast<char>(buf[i]);
        if (ch != '\n') {
          line += ch;
          if (line.size() <= gripper::kMaxLineBytes) continue;
        }
        const bool blank = line.find_first_not_of(" \t\r") == std::string::npos;
        if (!blank || line.size() > gripper::kMaxLineBytes) {
          const std::string reply =
              line.size() > gripper::kMaxLineBytes ? kInvalidReply : answer(line);
          c.socket.send_all(
              rtde::ByteSpan{reinterpret_cast<const std::uint8_t*>(reply.data()), reply.size()},
              kSendTimeout);
        }
        line.clear();
      }
    }
  } catch (const rtde::SocketError&) {
    // Closed by the client, by disconnect_clients() or by stop(): a normal end.
  }
  {
    const std::lock_guard<std::mutex> lock(mutex);
    c.socket.close();
  }
  c.done = true;
}

std::string RobotiqSocketServer::Impl::answer(std::string_view line) {
  const RobotiqRequest request = gripper::parse_request(line);
  const std::lock_guard<std::mutex> lock(mutex);
  ++answered;
  if (request.kind == RobotiqRequest::Kind::kGet) {
    return gripper::format_value(request.get, register_value_locked(request.get));
  }
  if (request.kind != RobotiqRequest::Kind::kSet) return kInvalidReply;
  bool go_request = false;  // POS, SPE, FOR or GTO written
  for (std::size_t i = 0; i < request.set_count; ++i) {
    if (write_register_locked(request.sets[i])) go_request = true;
  }
  if (go_request && registers.gto == 1) {
    if (status.sta != gripper::kStaActive) {
      status.fault = registers.act == 1 ? kFaultActivationPending : kFaultNotActivated;
    } else {
      mailbox.pending = true;
      mailbox.pending_pos = registers.pos_request;
      mailbox.pending_speed = registers.speed;
      mailbox.pending_force = registers.force;
      mailbox.request = request;
    }
  }
  return std::string(gripper::kAckText);
}

// What GET `var` answers.
int RobotiqSocketServer::Impl::register_value_locked(RobotiqVar var) const {
  switch (var) {
    case RobotiqVar::kAct:
      return registers.act;
    case RobotiqVar::kGto:
      return registers.gto;
    case RobotiqVar::kAtr:
      return registers.atr;
    case RobotiqVar::kArd:
      return registers.ard;
    case RobotiqVar::kPos:
      return status.position;
    case RobotiqVar::kSpe:
      return registers.speed;
    case RobotiqVar::kFor:
      return registers.force;
    case RobotiqVar::kPre:
      return status.pre;
    case RobotiqVar::kObj:
      return status.obj;
    case RobotiqVar::kSta:
      return status.sta;
    case RobotiqVar::kFlt:
      return status.fault;
  }
  return 0;
}

// One SET pair; true when it asks for motion (POS, SPE, FOR or GTO).
bool RobotiqSocketServer::Impl::write_register_locked(const gripper::SetPair& p) {
  const int bit = p.value != 0 ? 1 : 0;
  switch (p.var) {
    case RobotiqVar::kAct:
      if (bit == 0) {
        status.sta = gripper::kStaReset;
        status.activation_left = 0;
        status.fault = 0;
      } else if (status.sta == gripper::kStaReset) {
        status.sta = gripper::kStaActivating;
        status.activation_left = std::max(options.activation_cycles, 1);
        status.fault = 0;
      }
      registers.act = bit;
      return false;
    case RobotiqVar::kGto:
      registers.gto = bit;
      return true;
    case RobotiqVar::kAtr:
      registers.atr = bit;
      return false;
    case RobotiqVar::kArd:
      registers.ard = bit;
      return false;
    case RobotiqVar::kPos:
      registers.pos_request = p.value;
      return true;
    case RobotiqVar::kSpe:
      registers.speed = p.value;
      return true;
    case RobotiqVar::kFor:
      registers.force = p.value;
      return true;
    case RobotiqVar::kPre:
    case RobotiqVar::kObj:
    case RobotiqVar::kSta:
    case RobotiqVar::kFlt:
      return false;  // parse_request refuses these
  }
  return false;
}

void RobotiqSocketServer::Impl::stop_all() {
  std::call_once(stopped, [this] {
    stop = true;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      for (const auto& c : connections) c->socket.shutdown();
    }
    accept_thread.join();  // joins the connection threads on its way out
    listener.close();
  });
}

RobotiqSocketServer::RobotiqSocketServer(RobotBackend& simulation,
                                         RobotiqSocketServerOptions options)
    : impl_(std::make_unique<Impl>(simulation, options)) {}

RobotiqSocketServer::~RobotiqSocketServer() {
  stop();
}

void RobotiqSocketServer::step_cycle() {
  Impl& m = *impl_;
  bool apply = false;
  int pos = 0;
  int spe = 0;
  int force = 0;
  RobotiqRequest request;
  {
    const std::lock_guard<std::mutex> lock(m.mutex);
    if (m.status.sta == gripper::kStaActivating && --m.status.activation_left <= 0)
      m.status.sta = gripper::kStaActive;
    if (m.mailbox.pending) {
      m.mailbox.pending = false;
      apply = true;
      pos = m.mailbox.pending_pos;
      spe = m.mailbox.pending_speed;
      force = m.mailbox.pending_force;
      request = m.mailbox.request;
      m.status.motion = true;
      m.status.closing = pos >= kPosHalf;
    }
    m.status.cycle_pre = m.registers.pos_request;
  }
  if (apply) {
    const RobotiqSocketServerOptions& o = m.options;
    const double force_N = gripper::value_from_register(force, {o.min_force_N, o.max_force_N});
    m.simulation.command_gripper(
        pos >= kPosHalf, force_N,
        gripper::value_from_register(spe, {o.min_speed_m_per_s, o.max_speed_m_per_s}));
    RobotiqGoTo go;
    go.position = pos;
    go.speed = spe;
    go.force = force;
    go.force_N = force_N;
    go.from_socket = true;
    go.set = request.sets;
    go.set_count = request.set_count;
    const std::lock_guard<std::mutex> lock(m.mutex);
    go.count = m.mailbox.applied.count + 1;
    m.mailbox.applied = go;
  }
  m.simulation.step_cycle();
}

double RobotiqSocketServer::timestamp_s() const {
  return impl_->simulation.timestamp_s();
}

RobotSnapshot RobotiqSocketServer::snapshot() {
  Impl& m = *impl_;
  const RobotSnapshot s = m.simulation.snapshot();
  const double open = m.options.open_width_m;
  const double counts = std::round(255.0 * (open - s.gripper_width_m) / open);
  const std::lock_guard<std::mutex> lock(m.mutex);
  m.status.position = static_cast<int>(std::clamp(counts, 0.0, 255.0));
  m.status.pre = m.status.cycle_pre;
  if (m.registers.gto == 0 || !m.status.motion || s.gripper_moving) {
    m.status.obj = gripper::kObjMoving;
  } else if (s.gripper_object_detected) {
    m.status.obj = m.status.closing ? gripper::kObjContactClosing : gripper::kObjContactOpening;
  } else {
    m.status.obj = gripper::kObjAtPosition;
  }
  return s;
}

void RobotiqSocketServer::command_speedl(const Vec6& twist_base, double accel_m_per_s2) {
  impl_->simulation.command_speedl(twist_base, accel_m_per_s2);
}

void RobotiqSocketServer::command_stop(double decel_m_per_s2) {
  impl_->simulation.command_stop(decel_m_per_s2);
}

void RobotiqSocketServer::command_gripper(bool close, double force_N, double speed_m_per_s) {
  Impl& m = *impl_;
  m.simulation.command_gripper(close, force_N, speed_m_per_s);
  const RobotiqSocketServerOptions& o = m.options;
  const std::lock_guard<std::mutex> lock(m.mutex);
  m.registers.pos_request = close ? 255 : 0;
  m.registers.force = gripper::register_from_value(force_N, {o.min_force_N, o.max_force_N});
  m.registers.speed =
      gripper::register_from_value(speed_m_per_s, {o.min_speed_m_per_s, o.max_speed_m_per_s});
  RobotiqGoTo go;
  go.position = m.registers.pos_request;
  go.speed = m.registers.speed;
  go.force = m.registers.force;
  go.force_N = force_N;
  go.count = m.mailbox.applied.count + 1;
  m.mailbox.applied = go;
  m.registers.gto = 1;
  m.status.motion = true;
  m.status.closing = close;
  m.mailbox.pending = false;  // the program's command is the latest
}

std::uint16_t RobotiqSocketServer::port() const {
  return impl_->bound_port;
}

int RobotiqSocketServer::clients() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  int open = 0;
  for (const auto& c : impl_->connections) open += c->done ? 0 : 1;
  return open;
}

long long RobotiqSocketServer::requests() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->answered;
}

RobotiqGoTo RobotiqSocketServer::last_go_to() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->mailbox.applied;
}

void RobotiqSocketServer::inject_fault(int code) {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->status.fault = code;
}

void RobotiqSocketServer::disconnect_clients() {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const auto& c : impl_->connections) c->socket.shutdown();
}

void RobotiqSocketServer::stop() {
  impl_->stop_all();
}

}  // namespace wabench::harness
