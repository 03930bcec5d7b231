// wabench serve: the Bullet simulation of a trial config served as a virtual UR5e over RTDE on
// loopback, in real time at 500 Hz, with optional fault injection.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "harness/trial/trial_config.hpp"
#include "harness/virtual_robot/bullet_backend.hpp"
#include "harness/virtual_robot/fault_schedule.hpp"
#include "harness/virtual_robot/robotiq_socket_server.hpp"
#include "harness/virtual_robot/virtual_ur5e_server.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/rtde/fields.hpp"

namespace wabench::apps {
namespace {

namespace hs = harness;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_signalled{false};
void on_signal(int) {
  g_signalled.store(true);
}

bool program_over(hs::ProgramStatus p) {
  return p == hs::ProgramStatus::kEnded || p == hs::ProgramStatus::kWatchdogStopped;
}

void print_stats(const hs::ServerStats& s) {
  std::printf(
      "served %lld cycles (%lld overruns, %lld periods skipped); packages: %lld sent, %lld "
      "dropped (injected), %lld skipped (client not reading); %lld input packages; programs: %d "
      "started, %d refused\n",
      s.cycles, s.overruns, s.skipped_periods, s.packages_sent, s.packages_dropped,
      s.packages_skipped, s.inputs_received, s.programs_started, s.programs_refused);
}

// The physics' verdict on every block, as `wabench run` takes it after the task.
void print_outcome(const hs::BulletBackend& backend) {
  const hs::World& world = backend.sim().world();
  const double line_x = world.params().bar_center_xy_base_m.x();
  for (int id = 0; id < world.truth().payload_count(); ++id) {
    const bool balanced = world.truth().resting_on_support(id);
    const double com_x = world.truth().payload_truth(id).com_base_m.x();
    std::printf("payload %d: %s, CoM %.2f mm from the support line\n", id,
                balanced ? "balanced on the support" : "not resting on the support",
                (com_x - line_x) * 1e3);
  }
}

// "5.8.2" -> {5, 8, 2, 0}; anything else names the option.
rtde::UrcontrolVersionReply parse_controller_version(const std::string& text) {
  rtde::UrcontrolVersionReply v;
  unsigned major = 0;
  unsigned minor = 0;
  unsigned bugfix = 0;
  char end = 0;
  // Each number 0-999: a real controller's are small, and an overflow would wrap silently.
  const bool digits = !text.empty() && text.find_first_not_of("0123456789.") == std::string::npos;
  if (!digits || std::sscanf(text.c_str(), "%u.%u.%u%c", &major, &minor, &bugfix, &end) != 3 ||
      text.size() > 11 || major > 999 || minor > 999 || bugfix > 999)
    throw std::invalid_argument("--controller-version '" + text +
                                "': expected MAJOR.MINOR.BUGFIX, each 0-999, e.g. 5.15.0");
  v.major = major;
  v.minor = minor;
  v.bugfix = bugfix;
  return v;
}

/// Serves until SIGINT/SIGTERM, --duration or (--exit-after-program) the program's end.
class ServeCommand final : public Command {
 public:
  explicit ServeCommand(CLI::App& app);
  int run() override;

 private:
  std::string config_path_;
  int rtde_port_ = 30004;
  int script_port_ = 30002;
  int gripper_port_ = 63352;  // used only when --port-gripper is given
  std::uint64_t seed_ = 0;
  std::vector<std::string> faults_;
  std::vector<std::string> not_found_;
  std::vector<std::string> in_use_;
  bool refuse_start_ = false;
  bool fieldbus_ = false;
  std::string controller_version_ = "5.15.0";
  double duration_s_ = 0.0;
  bool exit_after_program_ = false;
  int realtime_priority_ = 0;
};

ServeCommand::ServeCommand(CLI::App& app)
    : Command(app, "serve",
              "serve the Bullet simulation as a virtual UR5e over RTDE on loopback (real time, "
              "500 Hz)") {
  command_->add_option("config", config_path_, "trial config (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  command_->add_option("--port-rtde", rtde_port_, "RTDE port on 127.0.0.1 (0: any free port)")
      ->check(CLI::Range(0, 65535));
  command_
      ->add_option("--port-script", script_port_,
                   "script port on 127.0.0.1, like the secondary interface (0: any free)")
      ->check(CLI::Range(0, 65535));
  command_
      ->add_option("--port-gripper", gripper_port_,
                   "serve the Robotiq URCap's gripper socket (robot port 63352) on 127.0.0.1 "
                   "(0: any free port; default: not served)")
      ->check(CLI::Range(0, 65535));
  command_->add_option("--seed", seed_, "sensor-noise seed (overrides trial.seed)");
  command_->add_option("--fault", faults_,
                       "inject a fault T s of robot time after the program started: "
                       "protective_stop@T, drop:N@T, delay:MS[:N]@T, disconnect@T (repeatable)");
  command_->add_option("--not-found", not_found_, "answer NOT_FOUND for this output (repeatable)");
  command_->add_option("--in-use", in_use_, "answer IN_USE for this input (repeatable)");
  command_->add_flag("--refuse-start", refuse_start_, "refuse CONTROL_PACKAGE_START");
  command_
      ->add_option("--controller-version", controller_version_,
                   "controller software version to report, MAJOR.MINOR.BUGFIX (fields newer "
                   "than it are NOT_FOUND)")
      ->capture_default_str();
  command_->add_flag("--fieldbus", fieldbus_,
                     "a fieldbus adapter owns input registers 0-23 (IN_USE to RTDE)");
  command_->add_option("--duration", duration_s_, "serve this long [s] (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  command_
      ->add_option("--realtime-priority", realtime_priority_,
                   "SCHED_FIFO priority 1-99 for the 500 Hz cycle (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  command_->add_flag("--exit-after-program", exit_after_program_,
                     "exit once the robot program ended and every client left, after "
                     "trial.settle_time_s for the placed blocks to settle");
}

int ServeCommand::run() {
  hs::TrialConfig config = hs::trial_config_from_json(config::read_json_file(config_path_));
  if (command_->count("--seed") != 0) config.trial.seed = seed_;
  std::vector<hs::ScheduledFault> faults;
  for (const std::string& spec : faults_) faults.push_back(hs::parse_fault(spec));

  hs::BulletBackend backend(config);
  // The URCap's gripper socket sits between the server and the simulation (it hands socket
  // commands to the server's cycle thread).
  std::optional<hs::RobotiqSocketServer> gripper;
  if (command_->count("--port-gripper") != 0) {
    hs::RobotiqSocketServerOptions gripper_options;
    gripper_options.port = static_cast<std::uint16_t>(gripper_port_);
    gripper.emplace(backend, gripper_options);
  }
  hs::RobotBackend& served = gripper ? static_cast<hs::RobotBackend&>(*gripper) : backend;
  hs::FaultSchedule schedule(std::move(faults));
  const auto log = [](const std::string& line) {
    std::fprintf(stderr, "[virtual UR5e] %s\n", line.c_str());
  };
  std::atomic<hs::VirtualUr5eServer*> running{nullptr};
  hs::VirtualUr5eOptions options;
  options.version = parse_controller_version(controller_version_);
  options.rtde_port = static_cast<std::uint16_t>(rtde_port_);
  options.script_port = static_cast<std::uint16_t>(script_port_);
  options.fieldbus_owns_low_registers = fieldbus_;
  options.log = log;
  options.realtime_priority = realtime_priority_;
  // The cycle thread starts inside the constructor: faults fire once the pointer is set.
  options.on_cycle = [&](const hs::CycleRecord& r) {
    if (hs::VirtualUr5eServer* s = running.load()) schedule.on_cycle(r, *s, log);
  };
  hs::VirtualUr5eServer server(served, options);
  for (const std::string& name : not_found_) {
    if (!rtde::find_output_spec(name))
      throw std::invalid_argument("--not-found '" + name +
                                  "': expected an RTDE output the virtual UR5e serves (a name of "
                                  "robot/rtde/src/fields.cpp's output table or a register)");
    server.set_output_not_found(name);
  }
  for (const std::string& name : in_use_) {
    if (!rtde::find_input_spec(name))
      throw std::invalid_argument(
          "--in-use '" + name +
          "': expected an RTDE input (a name of robot/rtde/src/fields.cpp's "
          "input table or a register)");
    server.set_input_in_use(name);
  }
  server.set_refuse_start(refuse_start_);
  running.store(&server);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::string gripper_port =
      gripper ? "127.0.0.1:" + std::to_string(gripper->port()) : std::string("off");
  std::printf(
      "wabench serve: RTDE on 127.0.0.1:%u, script port 127.0.0.1:%u, gripper port %s; %s, "
      "seed %llu\n",
      static_cast<unsigned>(server.rtde_port()), static_cast<unsigned>(server.script_port()),
      gripper_port.c_str(), config_path_.c_str(),
      static_cast<unsigned long long>(config.trial.seed));
  std::fflush(stdout);

  const Clock::time_point begin = Clock::now();
  Clock::time_point over_since{};
  bool over = false;
  while (!g_signalled.load()) {
    const hs::ServerStats s = server.stats();
    if (duration_s_ > 0.0 &&
        std::chrono::duration<double>(Clock::now() - begin).count() >= duration_s_)
      break;
    if (exit_after_program_) {
      const bool now_over = program_over(s.program) && s.rtde_clients == 0;
      if (now_over && !over) over_since = Clock::now();
      over = now_over;
      if (over && std::chrono::duration<double>(Clock::now() - over_since).count() >=
                      config.trial.settle_time_s)
        break;
    }
    server.wait_until([](const hs::ServerStats&) { return g_signalled.load(); },
                      std::chrono::milliseconds(50));
  }
  server.stop();
  if (gripper) gripper->stop();
  running.store(nullptr);
  print_stats(server.stats());
  print_outcome(backend);
  return 0;
}

}  // namespace

std::unique_ptr<Command> make_serve_command(CLI::App& app) {
  return std::make_unique<ServeCommand>(app);
}

}  // namespace wabench::apps
