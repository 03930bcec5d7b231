#include "robot/gripper/robotiq_socket_gripper.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "robot/rtde/socket.hpp"

namespace wabench::gripper {
namespace {

using Clock = std::chrono::steady_clock;

// Command word: valid flag, close flag, FOR in bits 8-15, SPE in bits 0-7. One atomic word, so
// command() is a single store.
constexpr std::uint32_t kCommandValid = 1U << 31;
constexpr std::uint32_t kCommandClose = 1U << 16;
constexpr int kPosClosed = 255;
constexpr int kPosOpen = 0;
// A value reply without its newline counts as complete after this long without more bytes.
constexpr auto kQuiet = std::chrono::milliseconds(2);
constexpr auto kActivationPoll = std::chrono::milliseconds(10);

static_assert(std::atomic<double>::is_always_lock_free, "state() must be lock-free");
static_assert(std::atomic<std::int64_t>::is_always_lock_free, "state() must be lock-free");

// A request failed: no reply in time, a malformed reply, or a socket error.
class LinkError : public std::runtime_error {
 public:
  explicit LinkError(const std::string& message) : std::runtime_error(message) {}
};

// The reply text for a message: line ends shown, long text cut.
std::string shown(std::string_view text) {
  std::string out;
  for (const char c : text.substr(0, 40)) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  if (text.size() > 40) out += "...";
  return out;
}

std::string ms(std::chrono::milliseconds d) {
  return std::to_string(d.count()) + " ms";
}

[[noreturn]] void reject(const std::string& field, double value, const char* expected) {
  throw std::invalid_argument("invalid RobotiqSocketOptions." + field + " = " +
                              std::to_string(value) + ": expected " + expected);
}

}  // namespace

void RobotiqSocketOptions::validate() const {
  if (host.empty())
    throw std::invalid_argument(
        "invalid RobotiqSocketOptions.host = \"\": expected an IP address or host name");
  if (port == 0) reject("port", port, "a TCP port 1-65535");
  if (!(poll_hz > 0.0 && poll_hz <= 1000.0)) reject("poll_hz", poll_hz, "a rate in (0, 1000] Hz");
  if (connect_timeout.count() <= 0)
    reject("connect_timeout", static_cast<double>(connect_timeout.count()), "> 0 ms");
  if (reply_timeout.count() <= 0)
    reject("reply_timeout", static_cast<double>(reply_timeout.count()), "> 0 ms");
  if (activation_timeout.count() <= 0)
    reject("activation_timeout", static_cast<double>(activation_timeout.count()), "> 0 ms");
  if (!std::isfinite(open_width_m) || !std::isfinite(closed_width_m) ||
      open_width_m == closed_width_m)
    reject("open_width_m", open_width_m, "finite and different from closed_width_m");
  if (!(min_force_N >= 0.0 && std::isfinite(min_force_N)))
    reject("min_force_N", min_force_N, "a finite force >= 0");
  if (!(max_force_N > min_force_N && std::isfinite(max_force_N)))
    reject("max_force_N", max_force_N, "a finite force above min_force_N");
  if (!(min_speed_m_per_s >= 0.0 && std::isfinite(min_speed_m_per_s)))
    reject("min_speed_m_per_s", min_speed_m_per_s, "a finite speed >= 0");
  if (!(max_speed_m_per_s > min_speed_m_per_s && std::isfinite(max_speed_m_per_s)))
    reject("max_speed_m_per_s", max_speed_m_per_s, "a finite speed above min_speed_m_per_s");
}

// The request-reply link to the gripper's socket: one request at a time, its reply parsed.
class RobotiqLink {
 public:
  RobotiqLink(std::string where, std::chrono::milliseconds reply_timeout)
      : where_(std::move(where)), reply_timeout_(reply_timeout) {}
  rtde::TcpSocket& socket() { return socket_; }
  void send(const std::string& line);
  // The next reply; `raw` gets its text.
  RobotiqReply read_reply(const std::string& request, std::string& raw);
  void set(const SetPair* pairs, std::size_t count);
  int get(RobotiqVar var);

 private:
  const std::string where_;  // host:port
  const std::chrono::milliseconds reply_timeout_;
  rtde::TcpSocket socket_;
  std::string rx_;  // received, not yet parsed
};

// The state the poll thread publishes: a seqlock (one writer, the poll thread) over relaxed
// atomics.
struct PublishedState {
  std::atomic<std::uint32_t> seq{0};
  std::atomic<bool> connected{false};
  std::atomic<bool> moving{false};
  std::atomic<bool> object_detected{false};
  std::atomic<double> width_m{-1.0};
  std::atomic<int> position{-1};
  std::atomic<int> object_status{0};
  std::atomic<int> activation_status{0};
  std::atomic<int> fault{0};
  std::atomic<std::int64_t> poll_ns{0};
  std::atomic<std::uint64_t> polls{0};
  std::atomic<std::uint64_t> commands_sent{0};
};

// What the poll thread keeps of the requests it sent (the constructor's setup before it starts).
struct RequestState {
  std::uint32_t last_sent = 0;
  int requested_pos = -1;
  bool request_echoed = true;  // PRE has echoed the last request (nothing requested yet)
  int gto = 0;
  std::uint64_t sent_count = 0;
  std::uint64_t poll_count = 0;
};

struct RobotiqSocketGripper::Impl {
  explicit Impl(RobotiqSocketOptions o)
      : options(std::move(o)),
        where(options.host + ":" + std::to_string(options.port)),
        link(where, options.reply_timeout) {}

  // One status poll's readings.
  struct Status {
    int obj = 0;
    int pos = 0;
    int sta = 0;
    int flt = 0;
  };

  void setup();
  void activate();
  void wait_for_status(int expected, const char* after);
  Status poll();
  void poll_cycle();
  void publish(const Status& s);
  void publish_lost();
  void run();

  const RobotiqSocketOptions options;
  const std::string where;  // host:port
  RobotiqLink link;

  std::atomic<std::uint32_t> command_word{0};
  PublishedState published;
  RequestState request;  // poll thread only

  std::thread thread;
  mutable std::mutex mutex;  // guards stopping and error
  std::condition_variable cv;
  bool stopping = false;
  std::string error;
};

void RobotiqLink::send(const std::string& line) {
  try {
    socket_.send_all(
        rtde::ByteSpan{reinterpret_cast<const std::uint8_t*>(line.data()), line.size()},
        reply_timeout_);
  } catch (const rtde::SocketError& e) {
    throw LinkError(shown(line) + ": " + e.what());
  }
}

RobotiqReply RobotiqLink::read_reply(const std::string& request, std::string& raw) {
  const Clock::time_point deadline = Clock::now() + reply_timeout_;
  std::array<std::uint8_t, 256> buf{};
  while (true) {
    RobotiqReply reply = parse_reply(rx_);
    if (reply.kind == RobotiqReply::Kind::kIncomplete) {
      // Wait for more; a value reply whose newline never comes is taken once the line is quiet.
      const Clock::time_point until =
          rx_.empty() ? deadline : std::min(deadline, Clock::now() + kQuiet);
      std::size_t n = 0;
      try {
        n = socket_.receive_until(buf.data(), buf.size(), until);
      } catch (const rtde::SocketError& e) {
        throw LinkError(shown(request) + ": " + e.what());
      }
      if (n > 0) {
        rx_.append(reinterpret_cast<const char*>(buf.data()), n);
        continue;
      }
      if (!rx_.empty()) reply = parse_reply(rx_, /*end_of_data=*/true);
      if (reply.kind == RobotiqReply::Kind::kIncomplete) {
        if (Clock::now() >= deadline)
          throw LinkError(shown(request) + ": no reply within " + ms(reply_timeout_) +
                          (rx_.empty() ? std::string() : " (got '" + shown(rx_) + "')"));
        continue;
      }
    }
    if (reply.kind == RobotiqReply::Kind::kInvalid) {
      raw = rx_;
      rx_.clear();
      return reply;
    }
    raw = rx_.substr(0, reply.length);
    rx_.erase(0, reply.length);
    return reply;
  }
}

void RobotiqLink::set(const SetPair* pairs, std::size_t count) {
  const std::string line = format_set(pairs, count);
  send(line);
  std::string raw;
  const RobotiqReply reply = read_reply(line, raw);
  if (reply.kind != RobotiqReply::Kind::kAck)
    throw LinkError(shown(line) + ": expected 'ack', got '" + shown(raw) + "'");
}

int RobotiqLink::get(RobotiqVar var) {
  const std::string line = format_get(var);
  send(line);
  std::string raw;
  const RobotiqReply reply = read_reply(line, raw);
  if (reply.kind != RobotiqReply::Kind::kValue || reply.var != var)
    throw LinkError(shown(line) + ": expected '" + std::string(var_name(var)) + " <int>', got '" +
                    shown(raw) + "'");
  return reply.value;
}

RobotiqSocketGripper::Impl::Status RobotiqSocketGripper::Impl::poll() {
  Status s;
  s.obj = link.get(RobotiqVar::kObj);
  s.pos = link.get(RobotiqVar::kPos);
  s.sta = link.get(RobotiqVar::kSta);
  s.flt = link.get(RobotiqVar::kFlt);
  return s;
}

void RobotiqSocketGripper::Impl::publish(const Status& s) {
  ++request.poll_count;
  const bool go = request.gto == 1 && request.request_echoed;
  const std::uint32_t n = published.seq.load(std::memory_order_relaxed);
  published.seq.store(n + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  published.connected.store(true, std::memory_order_relaxed);
  published.moving.store(!request.request_echoed || (request.gto == 1 && s.obj == kObjMoving),
                         std::memory_order_relaxed);
  published.object_detected.store(
      go && (s.obj == kObjContactOpening || s.obj == kObjContactClosing),
      std::memory_order_relaxed);
  published.width_m.store(
      options.open_width_m + (options.closed_width_m - options.open_width_m) * s.pos / 255.0,
      std::memory_order_relaxed);
  published.position.store(s.pos, std::memory_order_relaxed);
  published.object_status.store(s.obj, std::memory_order_relaxed);
  published.activation_status.store(s.sta, std::memory_order_relaxed);
  published.fault.store(s.flt, std::memory_order_relaxed);
  published.poll_ns.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(),
      std::memory_order_relaxed);
  published.polls.store(request.poll_count, std::memory_order_relaxed);
  published.commands_sent.store(request.sent_count, std::memory_order_relaxed);
  published.seq.store(n + 2, std::memory_order_release);
}

void RobotiqSocketGripper::Impl::publish_lost() {
  const std::uint32_t n = published.seq.load(std::memory_order_relaxed);
  published.seq.store(n + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  published.connected.store(false, std::memory_order_relaxed);
  published.seq.store(n + 2, std::memory_order_release);
}

void RobotiqSocketGripper::Impl::wait_for_status(int expected, const char* after) {
  const Clock::time_point deadline = Clock::now() + options.activation_timeout;
  while (true) {
    const int sta = link.get(RobotiqVar::kSta);
    if (sta == expected) return;
    if (Clock::now() >= deadline)
      throw LinkError("STA = " + std::to_string(sta) + " " + ms(options.activation_timeout) +
                      " after " + after + ", expected " + std::to_string(expected));
    std::this_thread::sleep_for(kActivationPoll);
  }
}

void RobotiqSocketGripper::Impl::activate() {
  // Reset first, which also clears a latched fault, then activate.
  const SetPair reset[] = {{RobotiqVar::kAct, 0}, {RobotiqVar::kAtr, 0}};
  link.set(reset, 2);
  wait_for_status(kStaReset, "SET ACT 0");
  const SetPair act[] = {{RobotiqVar::kAct, 1}};
  link.set(act, 1);
  wait_for_status(kStaActive, "SET ACT 1");
  const int flt = link.get(RobotiqVar::kFlt);
  if (flt != 0)
    throw LinkError("FLT = " + std::to_string(flt) + " after activation, expected 0 (no fault)");
}

void RobotiqSocketGripper::Impl::setup() {
  try {
    link.socket() = rtde::TcpSocket::connect(options.host, options.port, options.connect_timeout);
  } catch (const rtde::SocketError& e) {
    throw RobotiqSetupError("Robotiq gripper at " + where + ": cannot connect (" + e.what() +
                            "); is the Robotiq URCap installed and the gripper powered?");
  }
  try {
    const int sta = link.get(RobotiqVar::kSta);
    const int flt = link.get(RobotiqVar::kFlt);
    if (sta != kStaActive || flt != 0) activate();
    request.gto = link.get(RobotiqVar::kGto);
    publish(poll());
  } catch (const LinkError& e) {
    throw RobotiqSetupError("Robotiq gripper at " + where + ": " + e.what());
  }
}

void RobotiqSocketGripper::Impl::poll_cycle() {
  const std::uint32_t word = command_word.load(std::memory_order_acquire);
  if ((word & kCommandValid) != 0 && word != request.last_sent) {
    const int pos = (word & kCommandClose) != 0 ? kPosClosed : kPosOpen;
    const SetPair go[] = {{RobotiqVar::kPos, pos},
                          {RobotiqVar::kSpe, static_cast<int>(word & 0xFFU)},
                          {RobotiqVar::kFor, static_cast<int>((word >> 8) & 0xFFU)},
                          {RobotiqVar::kGto, 1}};
    link.set(go, 4);
    request.last_sent = word;
    request.requested_pos = pos;
    request.request_echoed = false;
    request.gto = 1;
    ++request.sent_count;
  }
  if (!request.request_echoed)
    request.request_echoed = link.get(RobotiqVar::kPre) == request.requested_pos;
  publish(poll());
}

void RobotiqSocketGripper::Impl::run() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options.poll_hz));
  Clock::time_point next = Clock::now() + period;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex);
      if (cv.wait_until(lock, next, [this] { return stopping; })) return;
    }
    try {
      poll_cycle();
    } catch (const std::exception& e) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        error = "Robotiq gripper at " + where + ": " + e.what();
      }
      publish_lost();
      return;
    }
    next += period;
    const Clock::time_point now = Clock::now();
    if (next < now) next = now;  // late: poll again at once, then keep the rate
  }
}

RobotiqSocketGripper::RobotiqSocketGripper(RobotiqSocketOptions options) {
  options.validate();
  impl_ = std::make_unique<Impl>(std::move(options));
  impl_->setup();
  impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
}

RobotiqSocketGripper::~RobotiqSocketGripper() {
  stop();
}

void RobotiqSocketGripper::command(bool close, double force_N, double speed_m_per_s) noexcept {
  const RobotiqSocketOptions& o = impl_->options;
  const auto force =
      static_cast<std::uint32_t>(register_from_value(force_N, {o.min_force_N, o.max_force_N}));
  const auto speed = static_cast<std::uint32_t>(
      register_from_value(speed_m_per_s, {o.min_speed_m_per_s, o.max_speed_m_per_s}));
  const std::uint32_t word = kCommandValid | (close ? kCommandClose : 0U) | (force << 8) | speed;
  impl_->command_word.store(word, std::memory_order_release);
}

GripperFeedback RobotiqSocketGripper::state() const noexcept {
  const Impl& m = *impl_;
  GripperFeedback f;
  std::int64_t at_ns = 0;
  std::uint32_t before = 0;
  std::uint32_t after = 0;
  do {
    before = m.published.seq.load(std::memory_order_acquire);
    f.connected = m.published.connected.load(std::memory_order_relaxed);
    f.moving = m.published.moving.load(std::memory_order_relaxed);
    f.object_detected = m.published.object_detected.load(std::memory_order_relaxed);
    f.width_m = m.published.width_m.load(std::memory_order_relaxed);
    f.position = m.published.position.load(std::memory_order_relaxed);
    f.object_status = m.published.object_status.load(std::memory_order_relaxed);
    f.activation_status = m.published.activation_status.load(std::memory_order_relaxed);
    f.fault = m.published.fault.load(std::memory_order_relaxed);
    f.polls = m.published.polls.load(std::memory_order_relaxed);
    f.commands_sent = m.published.commands_sent.load(std::memory_order_relaxed);
    at_ns = m.published.poll_ns.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    after = m.published.seq.load(std::memory_order_relaxed);
  } while (before != after || (before & 1U) != 0);
  const std::int64_t now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  f.age_s = static_cast<double>(now_ns - at_ns) * 1e-9;
  return f;
}

void RobotiqSocketGripper::stop() {
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->link.socket().close();
}

std::string RobotiqSocketGripper::last_error() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->error;
}

const RobotiqSocketOptions& RobotiqSocketGripper::options() const {
  return impl_->options;
}

}  // namespace wabench::gripper
