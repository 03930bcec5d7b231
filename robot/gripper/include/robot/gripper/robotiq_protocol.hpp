#pragma once
/// The ASCII protocol of the Robotiq gripper URCap's server (port 63352 on the robot): one
/// request per line, `SET <VAR> <int> [<VAR> <int> ...]` answered `ack` (no newline), `GET <VAR>`
/// answered `<VAR> <int>` and a newline. Values are decimal integers (FLT 14 is fault 0x0E).
///
/// Parsing and formatting only, no I/O, shared by the client (RobotiqSocketGripper) and the
/// virtual UR5e's server. parse_request() and parse_reply() never throw and never allocate.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace wabench::gripper {

/// The server's variables (three letters on the wire).
enum class RobotiqVar : std::uint8_t {
  kAct,  ///< activation request: 0 reset, 1 activate
  kGto,  ///< go to the requested position: 0 stop, 1 go
  kAtr,  ///< automatic (emergency) release: 0 normal, 1 release
  kArd,  ///< automatic release direction: 0 closing, 1 opening ("ARD"; "ADR" read as alias)
  kPos,  ///< SET: position request 0 (open) - 255 (closed); GET: actual position
  kSpe,  ///< speed 0-255
  kFor,  ///< force 0-255
  kPre,  ///< echo of the position request
  kObj,  ///< 0 moving, 1 stopped by contact opening, 2 by contact closing, 3 at the request
  kSta,  ///< activation status: 0 reset, 1 activating, 3 active
  kFlt,  ///< fault code, 0 = none
};

/// Number of RobotiqVar values.
inline constexpr std::size_t kRobotiqVarCount = 11;
/// The URCap server's port on the robot.
inline constexpr std::uint16_t kRobotiqPort = 63352;
/// The reply to a SET.
inline constexpr std::string_view kAckText = "ack";
/// Most assignments a SET line may carry here.
inline constexpr std::size_t kMaxSetPairs = 8;
/// Longest request line accepted [bytes].
inline constexpr std::size_t kMaxLineBytes = 256;

/// OBJ values.
inline constexpr int kObjMoving = 0;
inline constexpr int kObjContactOpening = 1;
inline constexpr int kObjContactClosing = 2;
inline constexpr int kObjAtPosition = 3;
/// STA values.
inline constexpr int kStaReset = 0;
inline constexpr int kStaActivating = 1;
inline constexpr int kStaActive = 3;

/// A 2F-140's ranges (Robotiq's specification): FOR 0 about 10 N, FOR 255 about 125 N; SPE 0
/// about 30 mm/s, SPE 255 about 250 mm/s.
inline constexpr double k2F140MinForce_N = 10.0;
inline constexpr double k2F140MaxForce_N = 125.0;
inline constexpr double k2F140MinSpeed_m_per_s = 0.03;
inline constexpr double k2F140MaxSpeed_m_per_s = 0.25;

/// The affine map of FOR and SPE: register 0 is `at_0`, 255 is `at_255` (at_0 < at_255).
struct RegisterScale {
  double at_0 = 0.0;    ///< the quantity at register 0 (FOR: N, SPE: m/s)
  double at_255 = 0.0;  ///< the quantity at register 255
};
/// The register for `value`: 255 (value - at_0) / (at_255 - at_0), rounded, clamped to 0-255;
/// NaN gives 0. Real-time safe.
int register_from_value(double value, RegisterScale scale) noexcept;
/// The quantity register `reg` stands for: at_0 + (at_255 - at_0) reg / 255 (reg clamped to
/// 0-255). Real-time safe.
double value_from_register(int reg, RegisterScale scale) noexcept;

/// "ACT", "GTO", ...
std::string_view var_name(RobotiqVar var);
/// The variable named `name` (exact, upper case), or nullopt. "ADR" is taken for ARD too: the
/// URCap's own preamble writes ARD, some clients ADR.
std::optional<RobotiqVar> parse_var(std::string_view name);
/// True for the variables a client may SET (ACT, GTO, ATR, ARD, POS, SPE, FOR).
bool is_writable(RobotiqVar var);

/// One assignment of a SET line.
struct SetPair {
  RobotiqVar var = RobotiqVar::kAct;  ///< variable
  int value = 0;                      ///< its new value
};

/// A request line as a server reads it.
struct RobotiqRequest {
  enum class Kind : std::uint8_t { kSet, kGet, kInvalid };
  Kind kind = Kind::kInvalid;                ///< what the line asks
  std::array<SetPair, kMaxSetPairs> sets{};  ///< kSet: the assignments, in order
  std::size_t set_count = 0;                 ///< kSet: how many
  RobotiqVar get = RobotiqVar::kAct;         ///< kGet: the variable
};

/// Parses one request line (without its '\n'; a trailing '\r' and extra blanks are ignored).
/// kInvalid for an unknown command or variable, a SET of a read-only variable, a value that is
/// not a decimal integer 0-255, or more than kMaxSetPairs assignments.
RobotiqRequest parse_request(std::string_view line);

/// A reply as the client reads it.
struct RobotiqReply {
  enum class Kind : std::uint8_t { kAck, kValue, kIncomplete, kInvalid };
  Kind kind = Kind::kIncomplete;      ///< what the buffer starts with
  RobotiqVar var = RobotiqVar::kAct;  ///< kValue: the variable named
  int value = 0;                      ///< kValue: its value
  std::size_t length = 0;  ///< kAck / kValue: bytes taken, line ends and leading blank lines in
};

/// Parses the reply at the start of `buffer`. Blank line ends before it are skipped. `ack` is
/// complete by itself (a following "\r\n" or "\n" is taken too when present); `<VAR> <int>` is
/// complete at its '\n', or, when `end_of_data` (nothing more arrived for a while), at the end
/// of the buffer. kIncomplete while a prefix of a valid reply; kInvalid otherwise.
RobotiqReply parse_reply(std::string_view buffer, bool end_of_data = false);

/// "SET POS 255 SPE 128 FOR 50 GTO 1\n" from `count` pairs (client side; allocates).
std::string format_set(const SetPair* pairs, std::size_t count);
/// "GET POS\n" (client side; allocates).
std::string format_get(RobotiqVar var);
/// "POS 255\n", the reply to a GET (server side; allocates).
std::string format_value(RobotiqVar var, int value);

}  // namespace wabench::gripper
