// wabench sensor-noise, metrics, replay and twin: recorded runs (the UR5e runner's, or wabench
// run's) - the wrist sensor's noise and drift from a still stretch of a trace, a run folder's
// metrics, its recorded inputs replayed through the controller, and its simulated twin.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "controller/number_text.hpp"
#include "harness/hardware/robot_run.hpp"
#include "harness/noise/sensor_noise.hpp"
#include "robot/config/json_fields.hpp"

namespace wabench::apps {
namespace {

namespace hs = harness;
namespace fs = std::filesystem;
using config::ConfigError;
using controller::table_number_text;

// The metrics of one trial, as a run folder's trials.csv holds them.
void print_trial(const std::string& label, const hs::TrialResult& r) {
  const auto& m = r.metrics;
  const auto mm = [](double v) { return table_number_text(1e3 * v); };
  std::printf(
      "%s: status %s, mass error %s g, CoM error (%s, %s) mm (std %s, %s), correction command "
      "error %s mm, execution error %s mm, release CoM to line %s mm, sag %s mm, balanced %s, "
      "slip detected %s\n",
      label.c_str(), r.status.c_str(), mm(m.mass_error_kg).c_str(), mm(m.com_error_x_m).c_str(),
      mm(m.com_error_y_m).c_str(), mm(m.com_std_x_m).c_str(), mm(m.com_std_y_m).c_str(),
      mm(m.correction_command_error_m).c_str(), mm(m.execution_error_m).c_str(),
      mm(m.release_com_to_line_m).c_str(), mm(m.transport_sag_m).c_str(),
      table_number_text(m.balanced).c_str(), table_number_text(m.slip_detected).c_str());
}

class SensorNoiseCommand final : public Command {
 public:
  explicit SensorNoiseCommand(CLI::App& app)
      : Command(app, "sensor-noise",
                "white noise and drift of the wrist sensor per wrench component from a still "
                "stretch of a trace, and the controller.sensor keys to set") {
    command_->add_option("trace", trace_path_, "trace CSV (wabench run, the UR5e runner)")
        ->required()
        ->check(CLI::ExistingFile);
    command_->add_option("--from", from_s_,
                         "start of the still stretch, trace time time_s [s] (default: the "
                         "longest still stretch)");
    command_->add_option("--to", to_s_, "end of the still stretch, trace time time_s [s]");
    const CLI::Validator positive(
        [](std::string& text) {
          double v = 0.0;
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
          const bool ok =
              ec == std::errc() && end == text.data() + text.size() && v > 0.0 && std::isfinite(v);
          return ok ? std::string() : "got " + text + ", expected a number > 0";
        },
        "> 0");
    command_
        ->add_option("--still-speed", options_.still_speed_m_per_s,
                     "still: TCP speed at most this [m/s] (default 0.001)")
        ->check(positive);
    command_
        ->add_option("--still-rate", options_.still_rate_rad_per_s,
                     "still: TCP angular speed at most this [rad/s] (default 0.001)")
        ->check(positive);
  }

  int run() override {
    if (command_->count("--from") != 0) options_.from_s = from_s_;
    if (command_->count("--to") != 0) options_.to_s = to_s_;
    const auto report = hs::estimate_sensor_noise(hs::read_noise_trace(trace_path_), options_);
    std::printf("%s", hs::format_report(report).c_str());
    return 0;
  }

 private:
  std::string trace_path_;
  double from_s_ = 0.0;
  double to_s_ = 0.0;
  hs::SensorNoiseOptions options_;
};

class MetricsCommand final : public Command {
 public:
  explicit MetricsCommand(CLI::App& app)
      : Command(app, "metrics",
                "complete a robot run folder with trials.csv and summary.json, or make a run "
                "folder from any trace (--config, --out)") {
    command_->add_option("source", source_, "robot run folder, or a trace CSV")
        ->required()
        ->check(CLI::ExistingPath);
    command_->add_option("--observed", observed_text_,
                         "LAYER=balanced|toppled: the placement verdict seen on the robot "
                         "(repeatable; without it balanced stays empty)");
    command_->add_option("--config", config_path_, "with a trace: its trial config")
        ->check(CLI::ExistingFile);
    command_->add_option("--out", out_dir_, "with a trace: the run folder to make");
  }

  int run() override {
    std::vector<hs::Observation> observed;
    for (const auto& t : observed_text_) observed.push_back(hs::parse_observation(t));
    if (fs::is_directory(source_)) {
      if (!config_path_.empty() || !out_dir_.empty())
        throw ConfigError("--config and --out go with a trace; a run folder is completed in place");
      hs::CompletionNotes notes;
      print_trial(source_, hs::complete_run_folder(source_, observed, &notes));
      for (const auto& line : notes.replaced) std::printf("observed %s\n", line.c_str());
      std::printf("%s\n", trace::trace_gaps_text(notes.gaps).c_str());
      std::printf("wrote %s/trials.csv and summary.json\n", source_.c_str());
    } else {
      if (config_path_.empty() || out_dir_.empty())
        throw ConfigError(
            "metrics of a trace file needs --config (its trial config) and --out (the run "
            "folder to make)");
      print_trial(out_dir_, hs::run_folder_from_trace(source_, config_path_, out_dir_, observed));
    }
    return 0;
  }

 private:
  std::string source_;
  std::vector<std::string> observed_text_;
  std::string config_path_;
  std::string out_dir_;
};

class ReplayCommand final : public Command {
 public:
  explicit ReplayCommand(CLI::App& app)
      : Command(app, "replay",
                "feed a run folder's recorded controller inputs back through the controller "
                "library, open loop: bit for bit unchanged, or a variant with --set") {
    command_->add_option("run", run_dir_, "run folder with trace.csv (robot or wabench run)")
        ->required()
        ->check(CLI::ExistingDirectory);
    command_->add_option("--set", set_text_,
                         "PATH=VALUE: a controller parameter of the variant, e.g. "
                         "controller.com.remove_force_drift=false (repeatable)");
    command_->add_option("--out", out_dir_, "run folder of the replay (trace, trials.csv)");
  }

  // Exit 1 when an unchanged replay differs from the recording.
  int run() override {
    std::vector<hs::ReplaySetting> settings;
    for (const auto& t : set_text_) settings.push_back(hs::parse_replay_setting(t));
    const auto r = hs::replay_run_folder(run_dir_, settings, out_dir_);
    if (!r.variant) {
      if (r.difference) {
        const auto& d = *r.difference;
        std::printf("%s: replay differs at cycle %ld, column %s: recorded '%s', replayed '%s'\n",
                    run_dir_.c_str(), d.cycle, d.column.c_str(), d.recorded.c_str(),
                    d.replayed.c_str());
        return 1;
      }
      std::printf(
          "%s: %ld cycles replayed; every recorded command and estimate reproduced bit for "
          "bit\n",
          run_dir_.c_str(), r.cycles);
    } else {
      if (r.difference)
        std::printf("variant open loop from cycle %ld (first changed command: %s)\n",
                    r.difference->cycle, r.difference->column.c_str());
      else
        std::printf("variant: no command changed in %ld cycles\n", r.cycles);
    }
    if (!out_dir_.empty()) {
      print_trial(r.variant ? "variant (open loop)" : "replay", r.metrics);
      std::printf("wrote %s\n", out_dir_.c_str());
    }
    return 0;
  }

 private:
  std::string run_dir_;
  std::vector<std::string> set_text_;
  std::string out_dir_;
};

class TwinCommand final : public Command {
 public:
  explicit TwinCommand(CLI::App& app)
      : Command(app, "twin",
                "simulate the twin of a recorded run and compare them phase by phase") {
    command_->add_option("run", run_dir_, "robot run folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    command_->add_option("--out", out_dir_, "twin run folder (default RUN/twin)");
  }

  // Exit 1 when a row of the comparison is outside its twin.tolerances.
  int run() override {
    const bool default_out = out_dir_.empty();
    if (default_out) out_dir_ = (fs::path(run_dir_) / "twin").string();
    const auto report = hs::twin_run_folder(
        run_dir_, out_dir_,
        default_out ? "the default twin folder (give another with --out)" : "--out");
    std::printf("%s", hs::format_twin_table(report).c_str());
    print_trial("run ", report.run_metrics);
    print_trial("twin", report.twin_metrics);
    std::printf("wrote %s/twin.json\n", out_dir_.c_str());
    return report.passed() ? 0 : 1;
  }

 private:
  std::string run_dir_;
  std::string out_dir_;
};

}  // namespace

std::unique_ptr<Command> make_sensor_noise_command(CLI::App& app) {
  return std::make_unique<SensorNoiseCommand>(app);
}
std::unique_ptr<Command> make_metrics_command(CLI::App& app) {
  return std::make_unique<MetricsCommand>(app);
}
std::unique_ptr<Command> make_replay_command(CLI::App& app) {
  return std::make_unique<ReplayCommand>(app);
}
std::unique_ptr<Command> make_twin_command(CLI::App& app) {
  return std::make_unique<TwinCommand>(app);
}

}  // namespace wabench::apps
