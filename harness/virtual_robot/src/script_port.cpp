// The virtual UR5e's script port: program text read until the connection closes or a top-level
// `def ... end` block (or a statement outside any def) is complete; the runner's program is
// handed to the cycle, anything else refused with a text message to every RTDE client.
#include <array>
#include <string_view>

#include "robot/trace/run_files.hpp"
#include "server_impl.hpp"

namespace wabench::harness {
namespace {

using server::kPoll;

constexpr std::size_t kMaxScriptBytes = 1 << 20;

}  // namespace

void VirtualUr5eServer::Impl::script_loop() {
  std::array<std::uint8_t, 4096> buf{};
  while (!stop_) {
    std::optional<rtde::TcpSocket> conn;
    try {
      conn = script_listener_.accept(kPoll);
    } catch (const rtde::SocketError& e) {
      log(std::string("script accept failed: ") + e.what());
    }
    if (!conn) {
      continue;
    }
    ScriptAssembler assembler;
    std::size_t received = 0;
    try {
      while (!stop_) {
        const std::size_t n = conn->receive(buf.data(), buf.size(), kPoll);
        if (n == 0) {
          continue;
        }
        received += n;
        if (received > kMaxScriptBytes) {
          log("script connection " + conn->peer() + " sent more than 1 MiB; closing it");
          break;
        }
        // Bytes as text: URScript is ASCII.
        assembler.feed(std::string_view(reinterpret_cast<const char*>(buf.data()), n));
        while (std::optional<std::string> program = assembler.next_program()) {
          handle_upload(*program);
        }
      }
    } catch (const rtde::SocketError&) {
      // The sender closed the connection: what is left is the last program.
    }
    const std::string rest = assembler.take_rest();
    if (!stop_ && rest.find_first_not_of(" \t\r\n") != std::string::npos) {
      handle_upload(rest);
    }
  }
}

void VirtualUr5eServer::Impl::handle_upload(const std::string& text) {
  ProgramParse parse = parse_wabench_program(text);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (parse.program) {
    requests_.pending_program = std::move(parse.program);
    requests_.abort_program = false;
    ++stats_.programs_started;
    // The bytes' SHA-256, as the runner's run folder records the program it sent.
    log("program wabench_speedl accepted (" + std::to_string(text.size()) + " bytes, sha256 " +
        trace::sha256_hex(text) + ")");
  } else {
    requests_.pending_program.reset();
    requests_.abort_program = true;
    ++stats_.programs_refused;
    stats_.last_refusal = parse.error;
    const std::string message = "script refused: " + parse.error;
    broadcast_text_locked(message, rtde::MessageLevel::kError);
    log(message);
  }
  cv_.notify_all();
}

}  // namespace wabench::harness
